//! `configs/teleop.toml`: the robots, calibration, every RMP's gains, obstacles, rates, read
//! through `kinecorr_config`. Unknown keys are errors; every key has a documented default, the
//! shipped file's value (`docs/teleop.md`).

use kinecorr_config::{ConfigError, TomlConfig, non_negative, positive};
use kinecorr_correspondence::{CorrespondenceConfig, PoseMetric};
use serde::{Deserialize, Serialize};

use crate::calibration::CalibrationConfig;
use crate::geometry::Obstacle;
use crate::leaves::{Barrier, CorrespondenceGains, Damping};

/// Joint-limit RMP: barriers on each joint's distance to its position limits (inside a margin),
/// and braking near its velocity limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointLimitConfig {
    /// The barrier on distances to the position limits, rad.
    pub barrier: Barrier,
    /// Kept clear of each position limit, rad.
    pub margin: f64,
    /// Fraction of the URDF velocity limit where braking starts.
    pub velocity_onset: f64,
    /// Braking gain, 1/s.
    pub velocity_gain: f64,
    /// Metric weight of the braking at the limit.
    pub velocity_weight: f64,
}

impl Default for JointLimitConfig {
    fn default() -> Self {
        Self {
            barrier: Barrier::radians(),
            margin: 0.05,
            velocity_onset: 0.7,
            velocity_gain: 20.0,
            velocity_weight: 20.0,
        }
    }
}

/// Self-collision RMP: barriers on the gaps between spheres of links that are not neighbours.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SelfCollisionConfig {
    /// Whether the gaps are watched. A follower without collision shapes is refused while this
    /// is on (or obstacles are given); off, it runs without these RMPs. Default true.
    pub enabled: bool,
    /// The barrier on each gap, m.
    pub barrier: Barrier,
    /// Links this many joints apart or fewer along the tree are not checked (they touch by
    /// design). Default 2.
    pub skip_neighbours: usize,
}

impl Default for SelfCollisionConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            barrier: Barrier::self_collision(),
            skip_neighbours: 2,
        }
    }
}

/// Rates and limits of the loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoopConfig {
    /// Control rate, Hz. Default 1000.
    pub rate_hz: f64,
    /// With no valid leader message for this long the follower holds still, s. Default 0.1.
    pub stale_after_s: f64,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            stale_after_s: 0.1,
        }
    }
}

/// Every RMP's gains.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RmpConfig {
    /// The correspondence RMP (Eq. 5).
    pub correspondence: CorrespondenceGains,
    /// Joint position and velocity limits.
    pub joint_limit: JointLimitConfig,
    /// Self-collision.
    pub self_collision: SelfCollisionConfig,
    /// Obstacle avoidance (one barrier per link sphere and obstacle). Default
    /// [`Barrier::obstacles`].
    pub obstacle: Barrier,
    /// Damping.
    pub damping: Damping,
}

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeleopConfig {
    /// Leader URDF ("builtin:panda" or a path). Default "builtin:panda".
    pub leader: String,
    /// Follower URDF ("builtin:ur10e" or a path). Default "builtin:ur10e".
    pub follower: String,
    /// Calibration and home poses.
    pub calibration: CalibrationConfig,
    /// X* settings (same keys as `configs/correspondence.toml`).
    pub correspondence: CorrespondenceConfig,
    /// The RMPs.
    pub rmp: RmpConfig,
    /// Obstacles in the follower's world.
    pub obstacle: Vec<Obstacle>,
    /// Rates.
    #[serde(rename = "loop")]
    pub control: LoopConfig,
}

impl Default for TeleopConfig {
    fn default() -> Self {
        Self {
            leader: "builtin:panda".into(),
            follower: "builtin:ur10e".into(),
            calibration: CalibrationConfig::default(),
            correspondence: CorrespondenceConfig {
                // The RMP pulls along grad d_C: smooth at the target, or it chatters there.
                distance: PoseMetric {
                    smoothing: 0.05,
                    ..PoseMetric::default()
                },
                ..CorrespondenceConfig::default()
            },
            rmp: RmpConfig::default(),
            obstacle: Vec::new(),
            control: LoopConfig::default(),
        }
    }
}

impl TomlConfig for TeleopConfig {
    /// Checks ranges; the message names the key.
    fn validate(&self) -> Result<(), ConfigError> {
        self.correspondence
            .validate()
            .map_err(|e| e.under("correspondence"))?;
        positive("loop.rate_hz", self.control.rate_hz)?;
        positive("loop.stale_after_s", self.control.stale_after_s)?;
        let c = &self.rmp.correspondence;
        non_negative("rmp.correspondence.kp", c.kp)?;
        non_negative("rmp.correspondence.kv", c.kv)?;
        non_negative("rmp.correspondence.metric_scale", c.metric_scale)?;
        positive("rmp.correspondence.metric_floor", c.metric_floor)?;
        for (key, b) in [
            ("rmp.joint_limit.barrier", &self.rmp.joint_limit.barrier),
            (
                "rmp.self_collision.barrier",
                &self.rmp.self_collision.barrier,
            ),
            ("rmp.obstacle", &self.rmp.obstacle),
        ] {
            non_negative(&format!("{key}.gain"), b.gain)?;
            non_negative(&format!("{key}.damping"), b.damping)?;
            positive(&format!("{key}.range"), b.range)?;
            non_negative(&format!("{key}.weight"), b.weight)?;
            if !(0.0..=1.0).contains(&b.floor) {
                return Err(ConfigError::key(
                    format!("{key}.floor"),
                    format!("{}: expected 0..1", b.floor),
                ));
            }
        }
        let j = &self.rmp.joint_limit;
        non_negative("rmp.joint_limit.margin", j.margin)?;
        positive("rmp.joint_limit.velocity_onset", j.velocity_onset)?;
        non_negative("rmp.joint_limit.velocity_gain", j.velocity_gain)?;
        non_negative("rmp.joint_limit.velocity_weight", j.velocity_weight)?;
        non_negative("rmp.damping.gain", self.rmp.damping.gain)?;
        positive("rmp.damping.weight", self.rmp.damping.weight)?;
        positive("calibration.scale_factor", self.calibration.scale_factor)?;
        for (k, o) in self.obstacle.iter().enumerate() {
            o.validate()
                .map_err(|m| ConfigError::key(format!("obstacle[{k}]"), m))?;
        }
        Ok(())
    }
}
