//! A state another simulator reached under this task's control (MuJoCo stepping the same
//! policy), scored and observed by the code `Env::step` runs, so that sim-to-sim figures are the
//! task's own.

use kinecorr_sim::RobotState;
use nalgebra::Vector3;

use super::{Env, StepResult, zero_action_targets};
use crate::error::Result;

/// A robot state another simulator reached under this task's control (`Env::evaluate`):
/// world coordinates, the configuration's joint order.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalState {
    /// The clip (its position in the batch's clips).
    pub clip: usize,
    /// The reference frame this state is compared with: the step's, as `Env::step` advances
    /// it (the episode's first state is its start frame; each control step adds one).
    pub frame: usize,
    /// Base pose, joint positions.
    pub config: kinecorr_correspondence::Configuration,
    /// Base linear velocity, world frame (m/s).
    pub base_linear_velocity: Vector3<f64>,
    /// Base angular velocity, world frame (rad/s).
    pub base_angular_velocity: Vector3<f64>,
    /// Joint velocities (rad/s).
    pub joint_velocities: Vec<f64>,
    /// The action that led to this state (the observation's `last_action`; zeros at a start).
    pub action: Vec<f32>,
    /// The action before it (the smoothness term's).
    pub previous_action: Vec<f32>,
}

/// What the task makes of an external state (`Env::evaluate`).
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The reward, its terms, the fall, the phase, as a step reaching the state would give.
    pub result: StepResult,
    /// The PD targets a zero action commands at the next control step (the action offset: the
    /// standing pose, or the reference's joint angles one frame on), rad; a policy's action `a`
    /// there asks for `offset + action_scale * a`.
    pub offset: Vec<f64>,
    /// d_C(reference, robot), metres.
    pub d_c: f64,
    /// The mean distance between X*'s matched nodes (person and robot), metres.
    pub joint_error: f64,
    /// The retargeted reference's base position at the state's frame.
    pub reference_base: Vector3<f64>,
    /// The robot graph's node positions in this state.
    pub robot_nodes: Vec<Vector3<f64>>,
    /// The person graph's node positions at the state's frame, placed as d_C sees them.
    pub reference_nodes: Vec<Vector3<f64>>,
}

impl Env {
    /// The observation, reward terms and termination of a state another simulator reached
    /// under this task's control, computed by the code `step` runs (the same d_C, PD torques,
    /// falls and observation terms), with this env's physical parameters; its own episode is
    /// left as it was. `out` receives the observation. Never truncates: the caller counts steps.
    pub fn evaluate(&mut self, s: &ExternalState, out: &mut [f32]) -> Result<Evaluation> {
        self.check_external(s)?;
        let state = RobotState {
            config: s.config.clone(),
            base_linear_velocity: s.base_linear_velocity,
            base_angular_velocity: s.base_angular_velocity,
            joint_velocities: s.joint_velocities.clone(),
        };
        // The episode's own place and state aside while the external one is scored.
        let episode = (
            std::mem::replace(&mut self.clip, s.clip),
            std::mem::replace(&mut self.frame, s.frame),
            std::mem::replace(&mut self.state, state),
            std::mem::replace(&mut self.last_action, s.previous_action.clone()),
            self.targets.clone(),
        );
        self.set_targets(&s.action, s.frame);
        let phase = self.phase();
        let (mut result, d_c) = self.score(&s.action, phase);
        result.truncated = false;
        self.observe(out);
        // d_C's pass left the robot's node poses in `poses`.
        let shared = self.shared.clone();
        let reference = &shared.clips[s.clip].reference;
        let expert = &reference.expert[s.frame];
        let pairs = &reference.calibration.correspondence().pairs;
        let joint_error = pairs
            .iter()
            .map(|&(i, a)| (expert[i].translation.vector - self.poses[a].translation.vector).norm())
            .sum::<f64>()
            / pairs.len().max(1) as f64;
        let robot_nodes = self.poses.iter().map(|p| p.translation.vector).collect();
        // `poses` keeps the external state's nodes: a snapshot computes its own.
        (
            self.clip,
            self.frame,
            self.state,
            self.last_action,
            self.targets,
        ) = episode;
        Ok(Evaluation {
            result,
            offset: zero_action_targets(&shared, s.clip, s.frame + 1).to_vec(),
            d_c,
            joint_error,
            reference_base: reference.robot[s.frame.min(reference.robot.len() - 1)]
                .base
                .translation
                .vector,
            robot_nodes,
            reference_nodes: expert.iter().map(|p| p.translation.vector).collect(),
        })
    }

    /// Refuses, naming the field, an external state this env cannot score: a clip or frame
    /// past the session's, a size that is not the robot's joints, a value that is not finite.
    fn check_external(&self, s: &ExternalState) -> Result<()> {
        let (nq, clips) = (self.shared.model.nq(), self.shared.clips.len());
        if s.clip >= clips {
            return Err(crate::error::argument(
                "state clip",
                format!("{}: expected below {clips} (the session's clips)", s.clip),
            ));
        }
        let frames = self.shared.clips[s.clip].reference.expert.len();
        if s.frame >= frames {
            return Err(crate::error::argument(
                "state frame",
                format!(
                    "{}: expected below {frames} (the reference frames of clip {:?})",
                    s.frame, self.shared.clips[s.clip].name
                ),
            ));
        }
        let wide = |a: &[f32]| a.iter().map(|&v| v as f64).collect::<Vec<f64>>();
        let base = &s.config.base;
        let fields: [(&str, Vec<f64>, Option<usize>); 8] = [
            (
                "base position",
                base.translation.vector.as_slice().to_vec(),
                None,
            ),
            (
                "base rotation",
                base.rotation.coords.as_slice().to_vec(),
                None,
            ),
            (
                "base linear velocity",
                s.base_linear_velocity.as_slice().to_vec(),
                None,
            ),
            (
                "base angular velocity",
                s.base_angular_velocity.as_slice().to_vec(),
                None,
            ),
            ("joint positions", s.config.q.clone(), Some(nq)),
            ("joint velocities", s.joint_velocities.clone(), Some(nq)),
            ("action", wide(&s.action), Some(nq)),
            ("previous action", wide(&s.previous_action), Some(nq)),
        ];
        for (what, values, size) in &fields {
            if let Some(n) = size.filter(|&n| n != values.len()) {
                return Err(crate::error::argument(
                    format!("state {what}"),
                    format!("{} values; expected {n} (the robot's joints)", values.len()),
                ));
            }
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(crate::error::argument(
                    format!("state {what}"),
                    format!("value {k} is {}; expected a finite number", values[k]),
                ));
            }
        }
        Ok(())
    }
}
