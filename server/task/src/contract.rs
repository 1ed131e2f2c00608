//! The deployment contract of a task: what a policy trained on it needs to run anywhere else
//! (another simulator, the robot): the joint order, the PD law and its gains, the rates, what
//! an action means, the observation term by term, the reference and its phase, the falls. It is
//! read off the same batch the server steps (the observation's terms are [`OBSERVATION`]), so
//! it cannot drift from the task; `kinecorr contract` prints it and `kinecorr-ship` writes it
//! beside every shipped policy.

use serde::Serialize;

use crate::batch::BatchEnv;
use crate::config::ActionOffset;
use crate::env::{OBSERVATION, ObservationDims, Termination};

/// The contract's format; a change of meaning changes it.
pub const FORMAT: &str = "kinecorr-contract/1";

/// What a deployment must match.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contract {
    /// [`FORMAT`].
    pub format: &'static str,
    /// The robot's name (its URDF's).
    pub robot: String,
    /// Joints in the order of actions and of the joint terms of the observation.
    pub joints: Vec<String>,
    /// The PD law on each joint.
    pub pd: Pd,
    /// Seconds per control step (one action, one observation).
    pub control_dt: f64,
    /// Seconds per physics step, and physics steps per control step.
    pub physics_dt: f64,
    /// Physics steps per control step.
    pub decimation: usize,
    /// What an action means.
    pub action: Action,
    /// The observation, term by term.
    pub observation: Observation,
    /// The reference the policy follows.
    pub reference: ReferenceRule,
    /// When an episode ends early (a deployment's safety stop).
    pub termination: Falls,
}

/// torque = kp (target - q) - kd qdot, clipped to the effort limit, per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pd {
    /// How the simulator applies it ("spring": implicit, "motor": rapier's motors).
    pub model: String,
    /// Stiffness per joint, N m/rad.
    pub kp: Vec<f64>,
    /// Damping per joint, N m s/rad (as configured; the implicit spring's own damping is the
    /// simulator's business).
    pub kd: Vec<f64>,
    /// Torque limit per joint, N m.
    pub effort_limit: Vec<f64>,
    /// Position range per joint (targets are clamped to it), rad.
    pub position_limits: Vec<[f64; 2]>,
}

/// target = offset + scale x action, clamped to the joint's range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Action {
    /// Values per action.
    pub size: usize,
    /// "standing" (the offset is `standing`) or "reference" (the offset is the reference's
    /// joint positions at the next control step: a residual policy).
    pub offset: &'static str,
    /// Radians per unit of action.
    pub scale: f64,
    /// The standing pose per joint, rad (the offset of "standing", and what the observation's
    /// joint positions are relative to).
    pub standing: Vec<f64>,
}

/// The observation's size and terms, in order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observation {
    /// Values per observation.
    pub size: usize,
    /// Its terms in order, each with its first index.
    pub terms: Vec<Term>,
}

/// One term of the observation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Term {
    /// Its name.
    pub name: &'static str,
    /// Its first index in the observation.
    pub start: usize,
    /// Its values.
    pub size: usize,
    /// Units, frame and order.
    pub meaning: &'static str,
}

/// Which clip and how its frames advance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReferenceRule {
    /// The clips, by name (the first is the default), as `kinecorr retarget` writes them.
    pub clips: Vec<String>,
    /// Control steps per cycle of the first clip.
    pub cycle_steps: usize,
    /// Whether it loops (else episodes end with it).
    pub looping: bool,
    /// The reference frame advances by one per control step from the episode's start frame;
    /// the phase is (frame mod cycle_steps) / cycle_steps.
    pub phase: &'static str,
    /// Frames ahead whose nodes enter the observation.
    pub lookahead: Vec<usize>,
}

/// The falls that end an episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Falls {
    /// The root below this height, m.
    pub min_base_height: f64,
    /// The root's up axis tilted past this, rad.
    pub max_tilt: f64,
    /// The causes an episode ends by, by code (`Stepped::termination`'s values).
    pub causes: Vec<&'static str>,
}

impl BatchEnv {
    /// The contract of this batch's task.
    pub fn contract(&self) -> Contract {
        let shared = self.shared();
        let (cfg, model) = (&shared.config, &shared.model);
        let mut joints = vec![String::new(); model.nq()];
        let (mut kp, mut kd, mut effort) = (
            vec![0.0; model.nq()],
            vec![0.0; model.nq()],
            vec![0.0; model.nq()],
        );
        let mut range = vec![[f64::NEG_INFINITY, f64::INFINITY]; model.nq()];
        for j in model.joints().iter().filter(|j| j.kind.dof() > 0) {
            for k in 0..j.kind.dof() {
                let i = j.q_offset + k;
                joints[i] = if j.kind.dof() == 1 {
                    j.name.clone()
                } else {
                    format!("{}[{k}]", j.name)
                };
                if let Some(g) = cfg.physics.gains_for(&j.name) {
                    (kp[i], kd[i]) = (g.kp, g.kd);
                }
                if let Some(l) = j.limits {
                    effort[i] = l.effort * cfg.physics.torque_limit_scale;
                    range[i] = [l.lower, l.upper];
                }
            }
        }
        let dims = ObservationDims {
            nq: model.nq(),
            matched: shared.matched_expert.len(),
            lookahead: cfg.reference_lookahead.len(),
            clips: shared.clips.len(),
        };
        let mut start = 0;
        let terms = OBSERVATION
            .iter()
            .map(|t| {
                let size = (t.size)(&dims);
                start += size;
                Term {
                    name: t.name,
                    start: start - size,
                    size,
                    meaning: t.meaning,
                }
            })
            .filter(|t| t.size > 0)
            .collect();
        let first = &shared.clips[0].reference;
        Contract {
            format: FORMAT,
            robot: model.name().to_owned(),
            joints,
            pd: Pd {
                model: format!("{:?}", cfg.physics.pd).to_lowercase(),
                kp,
                kd,
                effort_limit: effort,
                position_limits: range,
            },
            control_dt: cfg.physics.control_dt(),
            physics_dt: cfg.physics.dt,
            decimation: cfg.physics.decimation,
            action: Action {
                size: self.action_size(),
                offset: match cfg.action_offset {
                    ActionOffset::Standing => "standing",
                    ActionOffset::Reference => "reference",
                },
                scale: cfg.action_scale,
                standing: shared.standing.clone(),
            },
            observation: Observation {
                size: self.observation_size(),
                terms,
            },
            reference: ReferenceRule {
                clips: shared.clips.iter().map(|c| c.name.clone()).collect(),
                cycle_steps: first.cycle_steps,
                looping: first.looping,
                phase: "the frame advances by one per control step; phase = (frame mod cycle_steps) / cycle_steps",
                lookahead: cfg.reference_lookahead.clone(),
            },
            termination: Falls {
                min_base_height: cfg.termination.min_base_height,
                max_tilt: cfg.termination.max_tilt,
                causes: Termination::ALL.iter().map(|t| t.name()).collect(),
            },
        }
    }
}
