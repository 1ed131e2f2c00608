//! BVH (Biovision hierarchy) motions as users bring them: any rotation channel order, End Sites,
//! a 6-channel root, an optional leading T-pose frame, any length unit.

use std::path::Path;

use kinecorr_correspondence::kinematics::JointKind;
use kinecorr_correspondence::{Configuration, KinematicModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, invalid};
use crate::motion::{Motion, UpAxis};

/// How to read a BVH file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BvhOptions {
    /// Metres per file unit (CMU conversions: 0.056444; centimetres: 0.01; inches: 0.0254).
    /// Left out: detected from the skeleton's height (see [`detect_scale`]), and said so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Frame 0 is a T-pose, not part of the motion: it becomes the rest frame. Default false.
    pub tpose_frame: bool,
    /// The file's vertical axis, "y" or "z". Left out: detected (the skeleton's taller
    /// extent), and said so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub up: Option<UpAxis>,
}

/// Units BVH files come in, as (metres per unit, name).
const UNITS: [(f64, &str); 5] = [
    (1.0, "metres"),
    (0.01, "centimetres"),
    (0.001, "millimetres"),
    (0.0254, "inches"),
    (0.056444, "CMU units (0.056444 m)"),
];

/// The height of a person the unit detection aims for, metres.
const PERSON_HEIGHT: f64 = 1.7;

/// The vertical axis of a skeleton whose joints sit at `positions` (file units, zero pose): the
/// one of y and z along which it is taller (a standing or T-posed person is taller than deep).
pub fn detect_up(positions: &[Vector3<f64>]) -> (UpAxis, f64, f64) {
    let extent = |axis: usize| {
        let (lo, hi) = positions
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[axis]), hi.max(p[axis]))
            });
        (hi - lo).max(0.0)
    };
    let (y, z) = (extent(1), extent(2));
    (if z > y { UpAxis::Z } else { UpAxis::Y }, y, z)
}

/// The unit of a skeleton `height` file units tall: the one of [`UNITS`] that makes it closest
/// to a 1.7 m person (the units differ by factors of 2.2 or more, people by less).
pub fn detect_scale(height: f64) -> (f64, &'static str) {
    UNITS
        .iter()
        .copied()
        .min_by(|a, b| {
            let off = |s: f64| (height * s / PERSON_HEIGHT).ln().abs();
            off(a.0).total_cmp(&off(b.0))
        })
        .expect("UNITS is not empty")
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    Position(usize),
    Rotation(usize),
}

/// One joint of the hierarchy as read.
struct BvhJoint {
    name: String,
    parent: Option<usize>,
    offset: Vector3<f64>,
    channels: Vec<Channel>,
    line: usize,
}

struct Parser<'a> {
    origin: &'a str,
    lines: Vec<(usize, Vec<&'a str>)>,
    at: usize,
}

impl<'a> Parser<'a> {
    fn err(&self, line: usize, message: impl Into<String>) -> Error {
        Error::Bvh {
            origin: self.origin.to_owned(),
            line,
            message: message.into(),
        }
    }
    fn last_line(&self) -> usize {
        self.lines.last().map_or(1, |l| l.0)
    }
    fn next(&mut self, what: &str) -> Result<(usize, Vec<&'a str>)> {
        let l = self.lines.get(self.at).cloned().ok_or_else(|| {
            self.err(
                self.last_line(),
                format!("file ends early: expected {what}"),
            )
        })?;
        self.at += 1;
        Ok(l)
    }
    fn expect(&mut self, word: &str) -> Result<usize> {
        let (line, tokens) = self.next(word)?;
        if tokens.first().map(|t| t.eq_ignore_ascii_case(word)) != Some(true) {
            return Err(self.err(
                line,
                format!("expected {word:?}, found {:?}", tokens.join(" ")),
            ));
        }
        Ok(line)
    }
    fn offset(&mut self, scale: f64) -> Result<Vector3<f64>> {
        let (line, t) = self.next("OFFSET")?;
        if t.len() != 4 || !t[0].eq_ignore_ascii_case("OFFSET") {
            return Err(self.err(
                line,
                format!("expected \"OFFSET x y z\", found {:?}", t.join(" ")),
            ));
        }
        let mut v = [0.0; 3];
        for k in 0..3 {
            v[k] = t[k + 1]
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    self.err(
                        line,
                        format!("OFFSET value {:?} is not a finite number", t[k + 1]),
                    )
                })?;
        }
        Ok(Vector3::from(v) * scale)
    }

    /// Parses `{ OFFSET, CHANNELS, children }` of the joint just named.
    fn joint_body(
        &mut self,
        joints: &mut Vec<BvhJoint>,
        name: String,
        parent: Option<usize>,
        line: usize,
        scale: f64,
    ) -> Result<()> {
        self.expect("{")?;
        let offset = self.offset(scale)?;
        let (cline, t) = self.next("CHANNELS")?;
        if !t
            .first()
            .is_some_and(|w| w.eq_ignore_ascii_case("CHANNELS"))
        {
            return Err(self.err(
                cline,
                format!(
                    "expected \"CHANNELS n ...\" for joint {name:?}, found {:?}",
                    t.join(" ")
                ),
            ));
        }
        let n: usize = t
            .get(1)
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| self.err(cline, "CHANNELS needs a count"))?;
        if t.len() != n + 2 {
            return Err(self.err(
                cline,
                format!(
                    "joint {name:?} declares {n} channels but lists {}",
                    t.len().saturating_sub(2)
                ),
            ));
        }
        let mut channels = Vec::with_capacity(n);
        for word in &t[2..] {
            let axis = match word.chars().next().map(|c| c.to_ascii_lowercase()) {
                Some('x') => 0,
                Some('y') => 1,
                Some('z') => 2,
                _ => {
                    return Err(self.err(
                        cline,
                        format!("unknown channel {word:?}; expected X/Y/Z position or rotation"),
                    ));
                }
            };
            let kind = word[1..].to_ascii_lowercase();
            channels.push(match kind.as_str() {
                "position" => Channel::Position(axis),
                "rotation" => Channel::Rotation(axis),
                _ => {
                    return Err(self.err(
                        cline,
                        format!("unknown channel {word:?}; expected X/Y/Z position or rotation"),
                    ));
                }
            });
        }
        if parent.is_some() && channels.iter().any(|c| matches!(c, Channel::Position(_))) {
            return Err(self.err(
                cline,
                format!("joint {name:?} has position channels; only the root may translate"),
            ));
        }
        let rotations = channels
            .iter()
            .filter(|c| matches!(c, Channel::Rotation(_)))
            .count();
        if rotations != 0 && rotations != 3 {
            return Err(self.err(
                cline,
                format!("joint {name:?} has {rotations} rotation channels; expected 0 or 3"),
            ));
        }
        let me = joints.len();
        joints.push(BvhJoint {
            name,
            parent,
            offset,
            channels,
            line,
        });
        loop {
            let (l, t) = self.next("JOINT, End Site or }")?;
            match t.first().map(|w| w.to_ascii_uppercase()).as_deref() {
                Some("}") => return Ok(()),
                Some("JOINT") => {
                    let child = t
                        .get(1)
                        .ok_or_else(|| self.err(l, "JOINT needs a name"))?
                        .to_string();
                    self.joint_body(joints, child, Some(me), l, scale)?;
                }
                Some("END") => {
                    let name = format!("{}_end", joints[me].name);
                    self.expect("{")?;
                    let offset = self.offset(scale)?;
                    self.expect("}")?;
                    joints.push(BvhJoint {
                        name,
                        parent: Some(me),
                        offset,
                        channels: Vec::new(),
                        line: l,
                    });
                }
                _ => {
                    return Err(self.err(
                        l,
                        format!(
                            "expected JOINT, End Site or }} in joint {:?}, found {:?}",
                            joints[me].name,
                            t.join(" ")
                        ),
                    ));
                }
            }
        }
    }
}

/// Reads a BVH file into a motion in our convention (metres, Z up, walking along +X).
pub fn load_bvh(path: impl AsRef<Path>, options: &BvhOptions) -> Result<Motion> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_bvh(&text, &path.display().to_string(), options)
}

/// Parses BVH text; `origin` names it in errors.
pub fn parse_bvh(text: &str, origin: &str, options: &BvhOptions) -> Result<Motion> {
    if let Some(scale) = options.scale
        && !(scale.is_finite() && scale > 0.0)
    {
        return Err(invalid(
            "bvh.scale",
            format!("{scale}: expected a finite value > 0 (metres per file unit)"),
        ));
    }
    let lines: Vec<(usize, Vec<&str>)> = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.split_whitespace().collect::<Vec<_>>()))
        .filter(|(_, t)| !t.is_empty())
        .collect();
    let mut p = Parser {
        origin,
        lines,
        at: 0,
    };
    p.expect("HIERARCHY")?;
    let (rline, t) = p.next("ROOT")?;
    if !t.first().is_some_and(|w| w.eq_ignore_ascii_case("ROOT")) || t.len() < 2 {
        return Err(p.err(
            rline,
            format!("expected \"ROOT name\", found {:?}", t.join(" ")),
        ));
    }
    let mut joints = Vec::new();
    p.joint_body(&mut joints, t[1].to_string(), None, rline, 1.0)?;
    let mut notes = Vec::new();
    let (scale, up) = units(&joints, options, &mut notes);
    for j in &mut joints {
        j.offset *= scale;
    }
    p.expect("MOTION")?;
    let (frames, frame_time) = p.motion_header(options)?;
    // Which joint each value belongs to, for messages.
    let owners: Vec<usize> = joints
        .iter()
        .enumerate()
        .flat_map(|(j, b)| std::iter::repeat_n(j, b.channels.len()))
        .collect();
    let width = owners.len();
    let skeleton = skeleton_of(&joints, origin)?;
    // Where each BVH joint's coordinates live in a configuration (ball joints only).
    let q_offsets: Vec<usize> = joints
        .iter()
        .map(|j| {
            skeleton
                .joint_index(&j.name)
                .map_or(usize::MAX, |k| skeleton.joints()[k].q_offset)
        })
        .collect();
    let mut configs = Vec::with_capacity(frames);
    let mut values = vec![0.0; width];
    for f in 0..frames {
        let (line, t) = p.lines.get(p.at).cloned().ok_or_else(|| {
            p.err(
                p.last_line(),
                format!("file ends after {f} of {frames} frames"),
            )
        })?;
        p.at += 1;
        if t.len() != width {
            return Err(p.err(
                line,
                format!(
                    "frame {f} has {} values; the hierarchy has {width} channels",
                    t.len()
                ),
            ));
        }
        for (k, word) in t.iter().enumerate() {
            values[k] = word
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    p.err(
                        line,
                        format!(
                            "value {} ({word:?}) of joint {:?} is not a finite number",
                            k + 1,
                            joints[owners[k]].name
                        ),
                    )
                })?;
        }
        configs.push(configuration(
            &joints, &q_offsets, &skeleton, &values, scale,
        ));
    }
    if let Some((line, _)) = p.lines.get(p.at) {
        return Err(p.err(
            *line,
            format!("more data after the {frames} frames the header announces"),
        ));
    }
    let rest = configs[0].clone();
    if options.tpose_frame {
        configs.remove(0);
    }
    let mut motion = Motion {
        name: origin.to_owned(),
        skeleton,
        frames: configs,
        frame_time,
        cycle_offset: None,
        rest,
        notes,
    };
    motion.to_convention(up);
    motion.validate()?;
    Ok(motion)
}

impl Parser<'_> {
    /// The MOTION section's header: its frame count (at least what `options` needs) and frame
    /// time (finite, > 0).
    fn motion_header(&mut self, options: &BvhOptions) -> Result<(usize, f64)> {
        let (fline, t) = self.next("Frames:")?;
        let frames: usize = match t.as_slice() {
            [w, n] if w.eq_ignore_ascii_case("Frames:") => n
                .parse()
                .map_err(|_| self.err(fline, format!("frame count {n:?} is not a whole number")))?,
            _ => {
                return Err(self.err(
                    fline,
                    format!("expected \"Frames: N\", found {:?}", t.join(" ")),
                ));
            }
        };
        let (tline, t) = self.next("Frame Time:")?;
        let frame_time: f64 = match t.as_slice() {
            [a, b, v] if a.eq_ignore_ascii_case("Frame") && b.eq_ignore_ascii_case("Time:") => v
                .parse()
                .map_err(|_| self.err(tline, format!("frame time {v:?} is not a number")))?,
            _ => {
                return Err(self.err(
                    tline,
                    format!("expected \"Frame Time: seconds\", found {:?}", t.join(" ")),
                ));
            }
        };
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(self.err(
                tline,
                format!("frame time {frame_time}: expected a finite value > 0"),
            ));
        }
        let needed = if options.tpose_frame { 2 } else { 1 };
        if frames < needed {
            return Err(self.err(
                fline,
                format!(
                    "{frames} frames: expected at least {needed}{}",
                    if options.tpose_frame {
                        " (a T-pose and one motion frame)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        Ok((frames, frame_time))
    }
}

/// The scale and up axis of a file, given or detected from its hierarchy (file units, before
/// scaling); what was detected is said in `notes`.
fn units(joints: &[BvhJoint], options: &BvhOptions, notes: &mut Vec<String>) -> (f64, UpAxis) {
    let mut positions: Vec<Vector3<f64>> = Vec::with_capacity(joints.len());
    for j in joints {
        let base = j.parent.map_or_else(Vector3::zeros, |p| positions[p]);
        positions.push(base + j.offset);
    }
    let (detected, y, z) = detect_up(&positions);
    let up = options.up.unwrap_or_else(|| {
        notes.push(format!(
            "assumed {} up: the skeleton is {y:.3} units tall along y and {z:.3} along z \
             (set [bvh] up or --bvh-up if that is wrong)",
            if detected == UpAxis::Z { "z" } else { "y" }
        ));
        detected
    });
    let scale = options.scale.unwrap_or_else(|| {
        let height = if up == UpAxis::Z { z } else { y };
        let (s, name) = detect_scale(height);
        notes.push(format!(
            "assumed {name}: the skeleton is {height:.3} units tall, {:.2} m at {s} m per unit \
             (set [bvh] scale or --bvh-scale if that is wrong)",
            height * s
        ));
        s
    });
    (scale, up)
}

/// The skeleton: the root joint is the root link; every other joint a ball joint (or a fixed
/// joint for End Sites and channel-less joints) at its OFFSET.
fn skeleton_of(joints: &[BvhJoint], origin: &str) -> Result<KinematicModel> {
    let mut b = KinematicModel::builder(origin.to_owned(), joints[0].name.clone(), 1.0);
    for j in &joints[1..] {
        b = if j.channels.is_empty() {
            b.marker(j.name.clone())
        } else {
            b.link(j.name.clone(), 1.0)
        };
    }
    for j in &joints[1..] {
        let parent = &joints[j.parent.expect("non-root joints have parents")];
        let kind = if j.channels.is_empty() {
            JointKind::Fixed
        } else {
            JointKind::Spherical
        };
        b = b.joint(
            j.name.clone(),
            kind,
            parent.name.clone(),
            j.name.clone(),
            Isometry3::translation(j.offset.x, j.offset.y, j.offset.z),
            None,
        );
    }
    b.build().map_err(|e| Error::Bvh {
        origin: origin.to_owned(),
        line: joints[0].line,
        message: e.to_string(),
    })
}

/// Euler angles in degrees applied in channel order: R = R_c1 R_c2 R_c3.
fn rotation(channels: &[Channel], values: &[f64]) -> UnitQuaternion<f64> {
    let axes = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
    let mut r = UnitQuaternion::identity();
    for (c, v) in channels.iter().zip(values) {
        if let Channel::Rotation(a) = c {
            r *= UnitQuaternion::from_axis_angle(&axes[*a], v.to_radians());
        }
    }
    r
}

fn configuration(
    joints: &[BvhJoint],
    q_offsets: &[usize],
    skeleton: &KinematicModel,
    values: &[f64],
    scale: f64,
) -> Configuration {
    let mut c = skeleton.zero_configuration();
    let mut at = 0;
    for (k, j) in joints.iter().enumerate() {
        let v = &values[at..at + j.channels.len()];
        at += j.channels.len();
        if k == 0 {
            let mut p = j.offset;
            for (ch, x) in j.channels.iter().zip(v) {
                if let Channel::Position(a) = ch {
                    p[*a] += x * scale;
                }
            }
            c.base = Isometry3::from_parts(Translation3::from(p), rotation(&j.channels, v));
        } else if !j.channels.is_empty() {
            let o = q_offsets[k];
            let r = rotation(&j.channels, v).scaled_axis();
            c.q[o..o + 3].copy_from_slice(r.as_slice());
        }
    }
    c
}
