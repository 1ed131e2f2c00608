//! A motion: a skeleton and its configurations over time, in one world convention (metres, Z up,
//! walking along +X), sampled at any time with proper rotation interpolation.

use kinecorr_correspondence::kinematics::JointKind;
use kinecorr_correspondence::{Configuration, KinematicModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};

/// The vertical axis of a source file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// Y up (BVH, DeepMimic). Default.
    #[default]
    Y,
    /// Z up (already our convention).
    Z,
}

/// A skeleton moving over time. Frames are uniformly spaced by `frame_time`.
#[derive(Clone, Debug)]
pub struct Motion {
    /// Name for messages (the file).
    pub name: String,
    /// The skeleton; root pose and joint coordinates come from the frames.
    pub skeleton: KinematicModel,
    /// Configurations, one per frame.
    pub frames: Vec<Configuration>,
    /// Seconds between frames.
    pub frame_time: f64,
    /// For a looping clip ("wrap"): the root's advance per cycle. The last frame is then the first
    /// pose of the next cycle, so one cycle lasts `(frames - 1) * frame_time`.
    pub cycle_offset: Option<Vector3<f64>>,
    /// The rest configuration used for calibration: the T-pose frame where the file has one,
    /// else the first frame.
    pub rest: Configuration,
    /// What the loader assumed where the file did not say (a BVH's detected unit and up axis),
    /// for the reports that read it.
    pub notes: Vec<String>,
}

impl Motion {
    /// Checks the invariants loaders promise: at least one frame, a positive frame time, finite
    /// numbers, configurations that fit the skeleton.
    pub fn validate(&self) -> Result<()> {
        if self.frames.is_empty() {
            return Err(invalid(
                &self.name,
                "the motion has no frames; expected at least one",
            ));
        }
        if !(self.frame_time.is_finite() && self.frame_time > 0.0) {
            return Err(invalid(
                &self.name,
                format!(
                    "frame time {}: expected a finite value > 0",
                    self.frame_time
                ),
            ));
        }
        if self.cycle_offset.is_some() && self.frames.len() < 2 {
            return Err(invalid(
                &self.name,
                "a looping clip needs at least two frames",
            ));
        }
        for (k, f) in self
            .frames
            .iter()
            .chain(std::iter::once(&self.rest))
            .enumerate()
        {
            self.skeleton
                .check_configuration(f)
                .map_err(|e| invalid(format!("{} frame {k}", self.name), e.to_string()))?;
        }
        Ok(())
    }

    /// Makes a looping clip's last frame exactly its first pose (the root advanced by the cycle
    /// offset). Mocap cycles rarely close exactly (the default walk's last frame differs from its
    /// first by up to 0.24 in a quaternion component); the remaining difference is spread linearly
    /// over the cycle, so tiled cycles meet without a jump.
    pub fn close_loop(&mut self) {
        let Some(offset) = self.cycle_offset else {
            return;
        };
        let n = self.frames.len();
        if n < 2 {
            return;
        }
        let (first, last) = (self.frames[0].clone(), self.frames[n - 1].clone());
        let base_delta = first.base.rotation * last.base.rotation.inverse();
        let translation_delta =
            first.base.translation.vector + offset - last.base.translation.vector;
        let joints: Vec<(JointKind, usize)> = self
            .skeleton
            .joints()
            .iter()
            .map(|j| (j.kind.clone(), j.q_offset))
            .collect();
        for (k, frame) in self.frames.iter_mut().enumerate() {
            let s = k as f64 / (n - 1) as f64;
            frame.base.rotation =
                slerp(&UnitQuaternion::identity(), &base_delta, s) * frame.base.rotation;
            frame.base.translation.vector += translation_delta * s;
            for (kind, o) in &joints {
                let o = *o;
                match kind {
                    JointKind::Fixed => {}
                    JointKind::Spherical => {
                        let rot = |c: &Configuration| {
                            UnitQuaternion::from_scaled_axis(Vector3::new(
                                c.q[o],
                                c.q[o + 1],
                                c.q[o + 2],
                            ))
                        };
                        let delta = rot(&first) * rot(&last).inverse();
                        let r = (slerp(&UnitQuaternion::identity(), &delta, s) * rot(frame))
                            .scaled_axis();
                        frame.q[o..o + 3].copy_from_slice(r.as_slice());
                    }
                    _ => frame.q[o] += (first.q[o] - last.q[o]) * s,
                }
            }
        }
    }

    /// Length of the clip in seconds (one cycle for a looping clip).
    pub fn duration(&self) -> f64 {
        (self.frames.len().saturating_sub(1)) as f64 * self.frame_time
    }

    /// The configuration at time `t` (seconds). Looping clips tile: cycle k adds k times the cycle
    /// offset to the root; other clips hold their first and last frames outside their span.
    pub fn sample(&self, t: f64) -> Configuration {
        let n = self.frames.len();
        if n == 1 {
            return self.frames[0].clone();
        }
        let span = self.duration();
        let (tau, shift) = match self.cycle_offset {
            Some(offset) => {
                let k = (t / span).floor();
                (t - k * span, offset * k)
            }
            None => (t.clamp(0.0, span), Vector3::zeros()),
        };
        let x = tau / self.frame_time;
        let i = (x.floor() as usize).min(n - 2);
        let a = (x - i as f64).clamp(0.0, 1.0);
        let mut c = interpolate(&self.skeleton, &self.frames[i], &self.frames[i + 1], a);
        c.base.translation.vector += shift;
        c
    }

    /// Samples `duration` seconds at `rate` Hz, starting at 0 (`rate * duration + 1` frames).
    pub fn resample(&self, rate: f64, duration: f64) -> Result<Vec<Configuration>> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(invalid(
                "rate",
                format!("{rate} Hz: expected a finite value > 0"),
            ));
        }
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(invalid(
                "duration",
                format!("{duration} s: expected a finite value >= 0"),
            ));
        }
        let count = (duration * rate).round() as usize + 1;
        Ok((0..count).map(|k| self.sample(k as f64 / rate)).collect())
    }

    /// Rotates (and never translates) the whole motion into our convention: Z up, and the root's
    /// overall displacement along +X (a clip that does not move keeps its heading).
    pub fn to_convention(&mut self, up: UpAxis) {
        let lift = match up {
            UpAxis::Y => {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
            }
            UpAxis::Z => UnitQuaternion::identity(),
        };
        let first = lift * self.frames[0].base.translation.vector;
        let last = lift * self.frames[self.frames.len() - 1].base.translation.vector;
        let travel = self.cycle_offset.map(|o| lift * o).unwrap_or(last - first);
        let yaw = if travel.xy().norm() > 0.01 {
            travel.y.atan2(travel.x)
        } else {
            0.0
        };
        let w = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -yaw) * lift;
        let turn = Isometry3::from_parts(Translation3::identity(), w);
        for c in self
            .frames
            .iter_mut()
            .chain(std::iter::once(&mut self.rest))
        {
            c.base = turn * c.base;
        }
        if let Some(o) = self.cycle_offset.as_mut() {
            *o = w * *o;
        }
    }
}

/// Blends two configurations of `model`: positions linearly, rotations (base, ball joints) by slerp.
pub fn interpolate(
    model: &KinematicModel,
    a: &Configuration,
    b: &Configuration,
    t: f64,
) -> Configuration {
    let base = Isometry3::from_parts(
        Translation3::from(
            a.base
                .translation
                .vector
                .lerp(&b.base.translation.vector, t),
        ),
        slerp(&a.base.rotation, &b.base.rotation, t),
    );
    let mut q = a.q.clone();
    for joint in model.joints() {
        let o = joint.q_offset;
        match joint.kind {
            JointKind::Fixed => {}
            JointKind::Spherical => {
                let ra =
                    UnitQuaternion::from_scaled_axis(Vector3::new(a.q[o], a.q[o + 1], a.q[o + 2]));
                let rb =
                    UnitQuaternion::from_scaled_axis(Vector3::new(b.q[o], b.q[o + 1], b.q[o + 2]));
                let r = slerp(&ra, &rb, t).scaled_axis();
                q[o..o + 3].copy_from_slice(r.as_slice());
            }
            _ => q[o] = a.q[o] + (b.q[o] - a.q[o]) * t,
        }
    }
    Configuration { base, q }
}

/// Shortest-path slerp (nalgebra flips hemispheres itself); equal rotations give `a`.
fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, t: f64) -> UnitQuaternion<f64> {
    a.try_slerp(b, t, 1e-12).unwrap_or(*a)
}
