//! The task configuration (`configs/h1_imitation.toml`): physics, reward terms and weights,
//! termination, episodes, actions, observations, domain randomisation, read through
//! `kinecorr_config`. Unknown keys are errors; a key left out takes the shipped file's value.

use std::collections::BTreeMap;

use kinecorr_config::{ConfigError, TomlConfig, positive};
use kinecorr_sim::PhysicsConfig;
use serde::{Deserialize, Serialize};

use crate::reward;

/// Reward settings: r = sum over terms of weight * term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// sigma of the paper's exp(-d_C / sigma), metres. Default 2.0.
    pub sigma: f64,
    /// Weight per term (see `reward::TERMS`); terms left out have weight 0. Default: the paper's
    /// reward alone, `correspondence = 1.0`.
    pub weights: BTreeMap<String, f64>,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            sigma: 2.0,
            weights: BTreeMap::from([("correspondence".to_string(), 1.0)]),
        }
    }
}

/// When an episode ends early.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerminationConfig {
    /// Fall: pelvis below this height, metres. Default 0.6.
    pub min_base_height: f64,
    /// Fall: torso tilt (angle between the base's up axis and the world's) above this, radians. Default 1.0.
    pub max_tilt: f64,
    /// Lost the reference: d_C above this, metres (none by default).
    pub max_d_c: Option<f64>,
}

impl Default for TerminationConfig {
    fn default() -> Self {
        Self {
            min_base_height: 0.6,
            max_tilt: 1.0,
            max_d_c: None,
        }
    }
}

/// Domain randomisation ranges, drawn per env at every reset ([low, high]; equal ends disable).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomizationConfig {
    /// Ground friction. Default [1.0, 1.0].
    pub friction: [f64; 2],
    /// Multiplies every link's mass. Default [1.0, 1.0].
    pub mass_scale: [f64; 2],
    /// Multiplies every PD gain. Default [1.0, 1.0].
    pub gain_scale: [f64; 2],
}

impl Default for RandomizationConfig {
    fn default() -> Self {
        Self {
            friction: [1.0, 1.0],
            mass_scale: [1.0, 1.0],
            gain_scale: [1.0, 1.0],
        }
    }
}

/// What an action of zero means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionOffset {
    /// Targets = standing pose + action_scale * action: the policy must produce the whole gait.
    Standing,
    /// Targets = the retargeted reference at the next control step + action_scale * action: the
    /// policy learns corrections to the reference (a residual policy), which needs far fewer
    /// samples; the reward is unchanged.
    Reference,
}

/// Where in the clip an episode starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ResetPhase {
    /// A random frame of the cycle at every reset (reference state initialisation).
    Random,
    /// Env k of a batch of n always starts at frame k * cycle / n: evenly spaced phases, the
    /// same at every reset (evaluation).
    Spread,
}

/// The whole task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// Physics (dt, decimation, solver, friction, gains).
    pub physics: PhysicsConfig,
    /// Reward terms.
    pub reward: RewardConfig,
    /// Early termination.
    pub termination: TerminationConfig,
    /// Episode length, seconds (truncation). Default 20.
    pub episode_length_s: f64,
    /// Targets = offset + action_scale * action, radians. Default 0.25.
    pub action_scale: f64,
    /// The offset actions are added to: "standing" (default) or "reference".
    pub action_offset: ActionOffset,
    /// Reference frames ahead whose matched node positions enter the observation (control steps).
    /// Default [1, 5].
    pub reference_lookahead: Vec<usize>,
    /// Uniform noise on joint angles at reset (reference state initialisation), radians. Default 0.02.
    pub reset_joint_noise: f64,
    /// Resets start with the reference's velocities (base and joints) instead of at rest. Default true.
    pub reset_with_velocity: bool,
    /// Start phases: "random" (default) or "spread" (evenly over the envs of a batch).
    pub reset_phase: ResetPhase,
    /// Domain randomisation.
    pub randomization: RandomizationConfig,
    /// The clips to imitate, by name (the server's clip file stems), with their sampling weights:
    /// each reset draws a clip by weight, then a phase. Empty (default): the server's default
    /// clip alone.
    pub clips: BTreeMap<String, f64>,
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            physics: PhysicsConfig::default(),
            reward: RewardConfig::default(),
            termination: TerminationConfig::default(),
            episode_length_s: 20.0,
            action_scale: 0.25,
            action_offset: ActionOffset::Standing,
            reference_lookahead: vec![1, 5],
            reset_joint_noise: 0.02,
            reset_with_velocity: true,
            reset_phase: ResetPhase::Random,
            randomization: RandomizationConfig::default(),
            clips: BTreeMap::new(),
        }
    }
}

impl TaskConfig {
    /// Control steps per episode.
    pub fn episode_steps(&self) -> usize {
        (self.episode_length_s / self.physics.control_dt()).round() as usize
    }
}

impl TomlConfig for TaskConfig {
    /// Checks ranges and term names; the message names the key.
    fn validate(&self) -> Result<(), ConfigError> {
        self.physics.validate().map_err(|e| e.under("physics"))?;
        positive("reward.sigma", self.reward.sigma)?;
        for (name, w) in &self.reward.weights {
            if reward::term(name).is_none() {
                return Err(ConfigError::key(
                    format!("reward.weights.{name}"),
                    format!(
                        "unknown term; expected one of {:?}",
                        reward::names().collect::<Vec<_>>()
                    ),
                ));
            }
            if !w.is_finite() {
                return Err(ConfigError::key(
                    format!("reward.weights.{name}"),
                    "expected a finite number",
                ));
            }
        }
        for (name, w) in &self.clips {
            positive(&format!("clips.{name}"), *w)?;
        }
        positive("episode_length_s", self.episode_length_s)?;
        positive("action_scale", self.action_scale)?;
        positive("termination.max_tilt", self.termination.max_tilt)?;
        if let Some(d) = self.termination.max_d_c {
            positive("termination.max_d_c", d)?;
        }
        if !(self.reset_joint_noise.is_finite() && self.reset_joint_noise >= 0.0) {
            return Err(ConfigError::key(
                "reset_joint_noise",
                "expected a finite value >= 0",
            ));
        }
        for (key, [lo, hi]) in [
            ("randomization.friction", self.randomization.friction),
            ("randomization.mass_scale", self.randomization.mass_scale),
            ("randomization.gain_scale", self.randomization.gain_scale),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
                return Err(ConfigError::key(
                    key,
                    format!("[{lo}, {hi}]: expected 0 < low <= high"),
                ));
            }
        }
        Ok(())
    }
}
