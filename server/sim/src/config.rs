//! Physics settings: time step, solver passes, ground friction, PD gains per joint, collisions.
//! The defaults are the shipped H1 task's `[physics]` (`configs/h1_imitation.toml`).

use std::collections::BTreeMap;

use kinecorr_config::{ConfigError, TomlConfig, non_negative, positive};
use serde::{Deserialize, Serialize};

/// PD gains for the joints whose name contains `pattern` (the longest matching pattern wins).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Stiffness, N m / rad.
    pub kp: f64,
    /// Damping, N m s / rad.
    pub kd: f64,
}

/// How the PD law is applied.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PdModel {
    /// rapier force-based joint motors: one velocity constraint per joint and solver substep,
    /// the torque clamped to the effort limit inside the solver.
    Motor,
    /// An implicit joint spring (kp) and joint damping (kd) in the multibody's own dynamics: no
    /// constraint rows, unconditionally stable at long steps. A joint whose PD torque predicted
    /// from the state at the start of the control step would exceed its effort limit takes the
    /// clamped motor for that step instead.
    #[default]
    Spring,
}

/// How the robot is simulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsConfig {
    /// Physics time step, seconds. Default 0.02 (as shipped).
    pub dt: f64,
    /// Physics steps per control step (50 Hz control at dt 0.005 needs 4). Default 1.
    pub decimation: usize,
    /// rapier substeps per physics step (`num_solver_iterations`). Default 1.
    pub substeps: usize,
    /// PGS passes per substep (`num_internal_pgs_iterations`). Default 4.
    pub pgs_iterations: usize,
    /// Ground friction coefficient. Default 1.0.
    pub friction: f64,
    /// Let the robot's links collide with each other. Default false (robot against ground only).
    pub self_collision: bool,
    /// Link-name patterns whose shapes touch the ground (e.g. `["ankle"]` for H1's feet); empty:
    /// every link. Without self-collision the other links get no collider at all, which the
    /// contact pipeline then never visits. Default `["ankle"]` (H1's feet, as shipped).
    pub ground_contact: Vec<String>,
    /// PD gains by joint-name pattern, e.g. `hip = { kp = 150, kd = 2 }`. Defaults: the public
    /// H1 RL gains (hip 150/2, knee 200/4, ankle 40/2, torso 300/6, shoulder 150/2, elbow 100/2).
    pub gains: BTreeMap<String, Gains>,
    /// Multiplies every joint's effort limit from the URDF. Default 1.0.
    pub torque_limit_scale: f64,
    /// Multiplies every link's mass and inertia (domain randomisation). Default 1.0.
    pub mass_scale: f64,
    /// How the PD law is applied: `"motor"` or `"spring"`. Default `"spring"`.
    pub pd: PdModel,
    /// With the spring PD: joint damping max(kd - kp h, 0) instead of kd, h the solver substep,
    /// since the implicit (backward Euler) spring already damps by kp h. Default true.
    pub spring_damping_correction: bool,
    /// The root link is fixed in the world (step responses of the joints alone). Default false.
    pub fixed_base: bool,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        let g = |kp: f64, kd: f64| Gains { kp, kd };
        let gains = BTreeMap::from([
            ("hip".to_string(), g(150.0, 2.0)),
            ("knee".to_string(), g(200.0, 4.0)),
            ("ankle".to_string(), g(40.0, 2.0)),
            ("torso".to_string(), g(300.0, 6.0)),
            ("shoulder".to_string(), g(150.0, 2.0)),
            ("elbow".to_string(), g(100.0, 2.0)),
        ]);
        Self {
            dt: 0.02,
            decimation: 1,
            substeps: 1,
            pgs_iterations: 4,
            friction: 1.0,
            self_collision: false,
            ground_contact: vec!["ankle".to_string()],
            gains,
            torque_limit_scale: 1.0,
            mass_scale: 1.0,
            pd: PdModel::Spring,
            spring_damping_correction: true,
            fixed_base: false,
        }
    }
}

impl PhysicsConfig {
    /// rapier's joint motors at 200 Hz (dt 0.005, 4 steps per 50 Hz control step), every link
    /// touching the ground, the shipped gains: the physics the motor tests and the benchmark's
    /// motor rows were measured with.
    pub fn motor() -> Self {
        Self {
            dt: 0.005,
            decimation: 4,
            ground_contact: Vec::new(),
            pd: PdModel::Motor,
            spring_damping_correction: false,
            ..Self::default()
        }
    }

    /// The documented stiff "stand" set, for tests of the physics: kp 5000 N m/rad and kd 50 on
    /// every joint, torque limits x10. Passive PD then holds the standing pose (at kp 1000 the
    /// knees sag 0.04 rad and the robot tips backwards within 2 s).
    pub fn stand() -> Self {
        let gains = BTreeMap::from([(
            String::new(),
            Gains {
                kp: 5000.0,
                kd: 50.0,
            },
        )]);
        Self {
            gains,
            torque_limit_scale: 10.0,
            ..Self::motor()
        }
    }

    /// Gains for a joint: the entry with the longest pattern contained in its name.
    pub fn gains_for(&self, joint: &str) -> Option<&Gains> {
        self.gains
            .iter()
            .filter(|(p, _)| joint.contains(p.as_str()))
            .max_by_key(|(p, _)| p.len())
            .map(|(_, g)| g)
    }

    /// Control period, seconds.
    pub fn control_dt(&self) -> f64 {
        self.dt * self.decimation as f64
    }
}

impl TomlConfig for PhysicsConfig {
    /// Checks ranges; the message names the key.
    fn validate(&self) -> Result<(), ConfigError> {
        let bad = |key: &str, message: String| Err(ConfigError::key(key, message));
        positive("dt", self.dt)?;
        if self.decimation == 0 || self.substeps == 0 || self.pgs_iterations == 0 {
            return bad(
                "decimation/substeps/pgs_iterations",
                "expected at least 1 each".into(),
            );
        }
        non_negative("friction", self.friction)?;
        positive("mass_scale", self.mass_scale)?;
        positive("torque_limit_scale", self.torque_limit_scale)?;
        for (k, g) in &self.gains {
            if !(g.kp.is_finite() && g.kp >= 0.0 && g.kd.is_finite() && g.kd >= 0.0) {
                return bad(
                    &format!("gains.{k}"),
                    format!("kp {} kd {}: expected finite values >= 0", g.kp, g.kd),
                );
            }
        }
        Ok(())
    }
}
