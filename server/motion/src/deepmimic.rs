//! DeepMimic motions (`{"Loop": ..., "Frames": [[dt, root pos, root quat, joints...], ...]}`) with
//! their skeleton URDF, read with the same URDF code as robots.

use std::path::Path;

use kinecorr_correspondence::kinematics::JointKind;
use kinecorr_correspondence::{Configuration, KinematicModel};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::error::{Error, Result};
use crate::motion::{Motion, UpAxis, interpolate};

/// The frame layout of DeepMimic's humanoid: joint names in order; quaternions (w, x, y, z) for
/// ball joints, one angle for hinges.
pub const HUMANOID_LAYOUT: [&str; 12] = [
    "chest",
    "neck",
    "right_hip",
    "right_knee",
    "right_ankle",
    "right_shoulder",
    "right_elbow",
    "left_hip",
    "left_knee",
    "left_ankle",
    "left_shoulder",
    "left_elbow",
];

/// The DeepMimic humanoid URDF is written at four times human size.
pub const HUMANOID_SCALE: f64 = 0.25;

#[derive(Deserialize)]
struct File {
    #[serde(rename = "Loop")]
    looping: Option<String>,
    #[serde(rename = "Frames")]
    frames: Vec<Vec<f64>>,
}

/// Reads a DeepMimic motion and its skeleton (scaled by `skeleton_scale`, 0.25 for the humanoid).
pub fn load_deepmimic(
    motion: impl AsRef<Path>,
    skeleton: impl AsRef<Path>,
    skeleton_scale: f64,
) -> Result<Motion> {
    let (motion, skeleton) = (motion.as_ref(), skeleton.as_ref());
    let text = std::fs::read_to_string(motion).map_err(|source| Error::Io {
        path: motion.to_owned(),
        source,
    })?;
    let model = KinematicModel::from_urdf_file(skeleton)?;
    parse_deepmimic(
        &text,
        &motion.display().to_string(),
        model.scaled(skeleton_scale),
    )
}

/// Parses DeepMimic motion text against a skeleton already in metres.
pub fn parse_deepmimic(text: &str, origin: &str, skeleton: KinematicModel) -> Result<Motion> {
    let bad = |message: String| Error::DeepMimic {
        origin: origin.to_owned(),
        message,
    };
    let file: File =
        serde_json::from_str(text).map_err(|e| bad(format!("not a DeepMimic motion: {e}")))?;
    let mut layout = Vec::with_capacity(HUMANOID_LAYOUT.len());
    let mut width = 8;
    for name in HUMANOID_LAYOUT {
        let index = skeleton.joint_index(name).map_err(|_| {
            bad(format!(
                "the motion's joint {name:?} is not in the skeleton {:?}",
                skeleton.name()
            ))
        })?;
        let joint = &skeleton.joints()[index];
        let (values, kind) = match joint.kind {
            JointKind::Spherical => (4, "ball"),
            JointKind::Revolute { .. } | JointKind::Continuous { .. } => (1, "hinge"),
            _ => {
                return Err(bad(format!(
                    "skeleton joint {name:?} is {:?}; the motion needs a ball or hinge joint",
                    joint.kind
                )));
            }
        };
        layout.push((joint.q_offset, values, kind, name));
        width += values;
    }
    if file.frames.is_empty() {
        return Err(bad("the motion has no frames; expected at least one".into()));
    }
    let cycle = match file.looping.as_deref() {
        Some("wrap") => true,
        None | Some("none") => false,
        Some(other) => {
            return Err(bad(format!(
                "Loop {other:?}: expected \"wrap\" or \"none\""
            )));
        }
    };
    let mut frames = Vec::with_capacity(file.frames.len());
    let mut durations = Vec::with_capacity(file.frames.len());
    for (f, v) in file.frames.iter().enumerate() {
        if v.len() != width {
            return Err(bad(format!(
                "frame {f} has {} values; the skeleton's layout needs {width}",
                v.len()
            )));
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(bad(format!("frame {f} value {k} is not a finite number")));
        }
        // Every frame but the last gives the time to the next one.
        if f + 1 < file.frames.len() {
            if v[0] <= 0.0 {
                return Err(bad(format!("frame {f} lasts {} s: expected > 0", v[0])));
            }
            durations.push(v[0]);
        }
        let quat = |k: usize, what: &str| {
            let q = Quaternion::new(v[k], v[k + 1], v[k + 2], v[k + 3]);
            if q.norm() < 1e-6 {
                Err(bad(format!("frame {f}: {what} has a zero quaternion")))
            } else {
                Ok(UnitQuaternion::from_quaternion(q))
            }
        };
        let mut c = skeleton.zero_configuration();
        c.base = Isometry3::from_parts(Translation3::new(v[1], v[2], v[3]), quat(4, "the root")?);
        let mut at = 8;
        for &(o, n, _, name) in &layout {
            if n == 4 {
                let r = quat(at, name)?.scaled_axis();
                c.q[o..o + 3].copy_from_slice(r.as_slice());
            } else {
                c.q[o] = v[at];
            }
            at += n;
        }
        frames.push(c);
    }
    let cycle_offset = cycle.then(|| {
        let (a, b) = (
            &frames[0].base.translation.vector,
            &frames[frames.len() - 1].base.translation.vector,
        );
        Vector3::new(b.x - a.x, b.y - a.y, b.z - a.z)
    });
    let rest = frames[0].clone();
    let mut notes = Vec::new();
    let (frames, frame_time) = uniform(&skeleton, frames, &durations, &mut notes);
    let mut motion = Motion {
        name: origin.to_owned(),
        skeleton,
        frames,
        frame_time,
        cycle_offset,
        rest,
        notes,
    };
    motion.close_loop();
    motion.to_convention(UpAxis::Y);
    motion.validate()?;
    Ok(motion)
}

/// Frames `durations[k]` apart, as uniformly spaced ones: unchanged when they already are
/// (within 1 us); otherwise resampled at the shortest duration (DeepMimic allows a duration per
/// frame: the roll clip mixes 1/60 and 1/30 s), the first and last frames kept, and said so.
fn uniform(
    skeleton: &KinematicModel,
    frames: Vec<Configuration>,
    durations: &[f64],
    notes: &mut Vec<String>,
) -> (Vec<Configuration>, f64) {
    let Some(&first) = durations.first() else {
        return (frames, 1.0 / 30.0);
    };
    let (short, long) = durations
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    if long - short <= 1e-6 {
        return (frames, first);
    }
    let total: f64 = durations.iter().sum();
    let count = (total / short).round() as usize + 1;
    let dt = total / (count - 1) as f64;
    let mut out = Vec::with_capacity(count);
    let (mut k, mut start) = (0, 0.0);
    for i in 0..count {
        let t = i as f64 * dt;
        while k + 1 < durations.len() && t > start + durations[k] {
            start += durations[k];
            k += 1;
        }
        let a = ((t - start) / durations[k]).clamp(0.0, 1.0);
        out.push(interpolate(skeleton, &frames[k], &frames[k + 1], a));
    }
    notes.push(format!(
        "frames are {short:.4} to {long:.4} s apart; resampled to {count} frames {dt:.4} s apart"
    ));
    (out, dt)
}
