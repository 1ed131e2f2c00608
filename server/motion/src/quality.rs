//! A retargeted clip's quality, measured where the person's feet are planted: how far the
//! robot's stance foot slides (skate), sinks (penetration) or hovers (float), and whether the
//! joints stay within their ranges and speeds, with the clip's jerk. Thresholds are config
//! (`[quality]`); a clip past one is flagged with the figure, the threshold and its key, so a
//! library never trains on a bad clip unseen.
//!
//! Contact rule (stated once): a person's foot is planted in a frame when its node is within
//! `contact_height_m` of its own lowest height in the clip and moves slower than
//! `contact_speed_m_s` horizontally (both in the robot's scale, the person as calibrated).

use kinecorr_config::ConfigError;
use kinecorr_correspondence::{ForwardKinematics, KinematicModel};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::plausibility::Shapes;
use crate::trajectory::Trajectory;

/// The person's left and right foot node per frame, in the robot's world.
pub type PersonFeet = [Vec<Vector3<f64>>; 2];
/// The robot's left and right foot links.
pub type RobotFeet = [Vec<usize>; 2];

/// Contact detection and the thresholds past which a clip is flagged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QualityConfig {
    /// A planted foot is within this of its lowest height in the clip, metres. Default 0.03.
    pub contact_height_m: f64,
    /// A planted foot moves slower than this horizontally, m/s. Default 0.4.
    pub contact_speed_m_s: f64,
    /// Flag: median stance-foot slide per stance frame above this, cm. Default 1.0.
    pub skate_median_cm: f64,
    /// Flag: 95th percentile of the slide per stance frame above this, cm. Default 3.0.
    pub skate_p95_cm: f64,
    /// Flag: a stance foot deeper than this in the ground, mm. Default 5.
    pub penetration_mm: f64,
    /// Flag: a stance foot higher than this above the ground (median over stance frames), mm.
    /// Default 10.
    pub float_mm: f64,
    /// Flag: more frames than this with a joint outside its range. Default 0.
    pub joint_limit_frames: usize,
    /// Flag: more frames than this with a joint faster than its velocity limit. Default 0.
    pub joint_speed_frames: usize,
    /// Flag: the reference played under the task's PD with no policy (16 evenly spaced starts,
    /// falls only) stays up less than this, median, seconds. Default 1.5.
    pub min_survival_s: f64,
    /// Flag: more frames than this with two of the robot's links inside each other by more than
    /// `self_collision_mm` (links apart at the rest pose only). Default 0.
    pub self_collision_frames: usize,
    /// How deep two links must be inside each other to count, mm. Default 1.
    pub self_collision_mm: f64,
}

impl Default for QualityConfig {
    fn default() -> Self {
        Self {
            contact_height_m: 0.03,
            contact_speed_m_s: 0.4,
            skate_median_cm: 1.0,
            skate_p95_cm: 3.0,
            penetration_mm: 5.0,
            float_mm: 10.0,
            joint_limit_frames: 0,
            joint_speed_frames: 0,
            min_survival_s: 1.5,
            self_collision_frames: 0,
            self_collision_mm: 1.0,
        }
    }
}

impl QualityConfig {
    /// Every figure finite and > 0; the message names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (key, v) in [
            ("contact_height_m", self.contact_height_m),
            ("contact_speed_m_s", self.contact_speed_m_s),
            ("skate_median_cm", self.skate_median_cm),
            ("skate_p95_cm", self.skate_p95_cm),
            ("penetration_mm", self.penetration_mm),
            ("float_mm", self.float_mm),
            ("min_survival_s", self.min_survival_s),
            ("self_collision_mm", self.self_collision_mm),
        ] {
            kinecorr_config::positive(&format!("quality.{key}"), v)?;
        }
        Ok(())
    }
}

/// The quality figures of one clip.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Quality {
    /// Frames with the person's left and right foot planted.
    pub stance_frames: [usize; 2],
    /// The robot's stance foot sliding per stance frame (horizontal, the foot link's origin):
    /// median and 95th percentile, cm.
    pub skate_cm: [f64; 2],
    /// The stance foot's deepest point below the ground over stance frames, mm (0: never).
    pub stance_penetration_mm: f64,
    /// The stance foot's lowest point above the ground over stance frames: median and max, mm.
    pub stance_float_mm: [f64; 2],
    /// Frames with some joint outside its range.
    pub joint_limit_frames: usize,
    /// Frames with some joint faster than its velocity limit.
    pub joint_speed_frames: usize,
    /// RMS of the joints' jerk (third difference over the frame time), rad/s^3.
    pub jerk_rms: f64,
    /// The reference played under the task's PD with no policy: seconds up, median and
    /// shortest over the starts (None when not measured).
    pub survival_s: Option<[f64; 2]>,
    /// Frames with two links (apart at the rest pose) inside each other by more than
    /// `self_collision_mm`, and the deepest such overlap, mm (None when not measured: the
    /// collision shapes did not resolve).
    pub self_collision: Option<(usize, f64)>,
    /// Thresholds passed, each naming its figure and key; empty for a clip fit to train on.
    pub flags: Vec<String>,
}

impl Quality {
    /// Records the self-collision figures (`frames` past `cfg.self_collision_mm`, the deepest
    /// overlap in mm) and flags them past `cfg.self_collision_frames`.
    pub fn with_self_collision(
        mut self,
        frames: usize,
        deepest_mm: f64,
        cfg: &QualityConfig,
    ) -> Self {
        self.self_collision = Some((frames, deepest_mm));
        if frames > cfg.self_collision_frames {
            self.flags.push(format!(
                "frames with links inside each other by more than {} mm {frames} > {} (quality.self_collision_frames; deepest {deepest_mm:.1} mm)",
                cfg.self_collision_mm, cfg.self_collision_frames
            ));
        }
        self
    }

    /// Records the reference's open-loop survival (seconds per start) and flags it when the
    /// median is under `cfg.min_survival_s`.
    pub fn with_survival(mut self, seconds: &[f64], cfg: &QualityConfig) -> Self {
        if seconds.is_empty() {
            return self;
        }
        let mut s = seconds.to_vec();
        s.sort_by(f64::total_cmp);
        let median = s[s.len() / 2];
        self.survival_s = Some([median, s[0]]);
        if median < cfg.min_survival_s {
            self.flags.push(format!(
                "the reference alone stays up {median:.2} s median over {} starts < {} (quality.min_survival_s)",
                s.len(),
                cfg.min_survival_s
            ));
        }
        self
    }
}

/// Per side and frame of `person_feet` (sampled at `rate_hz`): whether the person's foot is
/// planted, by the module's contact rule.
pub fn planted_frames(
    person_feet: &PersonFeet,
    rate_hz: f64,
    cfg: &QualityConfig,
) -> [Vec<bool>; 2] {
    let dt = 1.0 / rate_hz;
    person_feet.each_ref().map(|track| {
        let lowest = track.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        (0..track.len())
            .map(|k| {
                let speed = if k + 1 < track.len() {
                    (track[k + 1] - track[k]).xy().norm() / dt
                } else if k > 0 {
                    (track[k] - track[k - 1]).xy().norm() / dt
                } else {
                    0.0
                };
                track[k].z - lowest < cfg.contact_height_m && speed < cfg.contact_speed_m_s
            })
            .collect()
    })
}

/// The frames past a joint's range, the frames past a joint's speed limit (both from the
/// description's limits, in configuration order) and the joints' RMS jerk, rad/s^3.
fn joint_figures(trajectory: &Trajectory, model: &KinematicModel) -> (usize, usize, f64) {
    let (n, dt) = (trajectory.len(), 1.0 / trajectory.rate_hz);
    let mut limits = vec![None; model.nq()];
    for j in model.joints() {
        if j.kind.dof() == 1 {
            limits[j.q_offset] = j.limits;
        }
    }
    let q: Vec<Vec<f64>> = (0..n).map(|k| trajectory.configuration(k).q).collect();
    const SLACK: f64 = 1e-6;
    let joint_limit_frames = q
        .iter()
        .filter(|q| {
            q.iter().zip(&limits).any(|(v, l)| {
                l.is_some_and(|l| {
                    l.upper > l.lower && (*v < l.lower - SLACK || *v > l.upper + SLACK)
                })
            })
        })
        .count();
    let joint_speed_frames = q
        .windows(2)
        .filter(|w| {
            w[0].iter().zip(&w[1]).zip(&limits).any(|((a, b), l)| {
                l.is_some_and(|l| l.velocity > 0.0 && (b - a).abs() / dt > l.velocity)
            })
        })
        .count();
    let jerks: Vec<f64> = q
        .windows(4)
        .flat_map(|w| {
            (0..w[0].len())
                .map(move |i| (w[3][i] - 3.0 * w[2][i] + 3.0 * w[1][i] - w[0][i]) / dt.powi(3))
        })
        .collect();
    let jerk_rms = if jerks.is_empty() {
        0.0
    } else {
        (jerks.iter().map(|j| j * j).sum::<f64>() / jerks.len() as f64).sqrt()
    };
    (joint_limit_frames, joint_speed_frames, jerk_rms)
}

/// Measures `trajectory` (the robot, `model` with its collision `shapes`) against the
/// person's foot tracks (`person_feet`: left and right foot node per frame, in the robot's
/// world) and the robot's feet (`robot_feet`: left and right foot links).
pub fn quality(
    trajectory: &Trajectory,
    model: &KinematicModel,
    shapes: &Shapes,
    person_feet: &PersonFeet,
    robot_feet: &RobotFeet,
    cfg: &QualityConfig,
) -> Quality {
    let n = trajectory.len();
    let mut fk = ForwardKinematics::new(model);
    // Per frame and side: the robot foot's lowest point and its links' mean origin.
    let mut low = vec![[f64::INFINITY; 2]; n];
    let mut at = vec![[Vector3::zeros(); 2]; n];
    for (k, (low, at)) in low.iter_mut().zip(&mut at).enumerate() {
        fk.update(model, &trajectory.configuration(k));
        for side in 0..2 {
            for &l in &robot_feet[side] {
                low[side] = low[side].min(shapes.lowest(l, &fk.link_poses[l]));
                at[side] += fk.link_poses[l].translation.vector;
            }
            at[side] /= robot_feet[side].len().max(1) as f64;
        }
    }
    let stance = planted_frames(person_feet, trajectory.rate_hz, cfg);
    let planted = |side: usize, k: usize| stance[side].get(k).copied().unwrap_or(false);
    let mut stance_frames = [0; 2];
    let (mut slides, mut floats) = (Vec::new(), Vec::new());
    let mut deepest: f64 = 0.0;
    for side in 0..2 {
        if robot_feet[side].is_empty() || person_feet[side].len() < n {
            continue;
        }
        for k in 0..n {
            if !planted(side, k) {
                continue;
            }
            stance_frames[side] += 1;
            let z = low[k][side];
            deepest = deepest.max(-z);
            floats.push(z.max(0.0));
            if k + 1 < n && planted(side, k + 1) {
                slides.push((at[k + 1][side] - at[k][side]).xy().norm());
            }
        }
    }
    let pct = |v: &mut Vec<f64>, p: f64| {
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * p).round() as usize]
    };
    let skate_cm = [
        100.0 * pct(&mut slides, 0.5),
        100.0 * pct(&mut slides, 0.95),
    ];
    let stance_float_mm = [
        1000.0 * pct(&mut floats, 0.5),
        1000.0 * floats.iter().copied().fold(0.0, f64::max),
    ];
    let (joint_limit_frames, joint_speed_frames, jerk_rms) = joint_figures(trajectory, model);
    let deepest_mm = 1000.0 * deepest.max(0.0);
    let flags = flags(
        cfg,
        stance_frames,
        skate_cm,
        [deepest_mm, stance_float_mm[0]],
        [joint_limit_frames, joint_speed_frames],
    );
    Quality {
        stance_frames,
        skate_cm,
        stance_penetration_mm: deepest_mm,
        stance_float_mm,
        joint_limit_frames,
        joint_speed_frames,
        jerk_rms,
        survival_s: None,
        self_collision: None,
        flags,
    }
}

/// The figures past `cfg`'s thresholds, each said with its key; a clip without stance frames.
fn flags(
    cfg: &QualityConfig,
    stance_frames: [usize; 2],
    skate_cm: [f64; 2],
    [deepest_mm, float_mm]: [f64; 2],
    [joint_limit_frames, joint_speed_frames]: [usize; 2],
) -> Vec<String> {
    let mut flags = Vec::new();
    if stance_frames == [0, 0] {
        flags.push(format!(
            "no stance frames: no frame has a person's foot within {} m of its lowest and slower than {} m/s (quality.contact_height_m, quality.contact_speed_m_s): its contacts cannot be found",
            cfg.contact_height_m, cfg.contact_speed_m_s
        ));
    }
    let mut over = |figure: f64, limit: f64, what: &str, key: &str| {
        if figure > limit {
            flags.push(format!("{what} {figure:.1} > {limit} (quality.{key})"));
        }
    };
    over(
        skate_cm[0],
        cfg.skate_median_cm,
        "foot skate median cm per stance frame",
        "skate_median_cm",
    );
    over(
        skate_cm[1],
        cfg.skate_p95_cm,
        "foot skate 95th percentile cm",
        "skate_p95_cm",
    );
    over(
        deepest_mm,
        cfg.penetration_mm,
        "stance foot penetration mm",
        "penetration_mm",
    );
    over(
        float_mm,
        cfg.float_mm,
        "stance foot float median mm",
        "float_mm",
    );
    over(
        joint_limit_frames as f64,
        cfg.joint_limit_frames as f64,
        "frames past a joint range",
        "joint_limit_frames",
    );
    over(
        joint_speed_frames as f64,
        cfg.joint_speed_frames as f64,
        "frames past a joint speed limit",
        "joint_speed_frames",
    );
    flags
}
