//! The reference the task imitates: the calibrated person's node poses and the retargeted robot
//! trajectory, sampled at the control rate over one cycle plus an episode plus the lookahead.

use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel};
use kinecorr_motion::{Calibration, Motion, Retargeter, RetargetingConfig};
use nalgebra::{Isometry3, Vector3};

use crate::error::Result;

/// What the task imitates.
pub struct Reference {
    /// Person to robot: X*, placement, the robot's graph.
    pub calibration: Calibration,
    /// Frames per second (the control rate).
    pub rate: f64,
    /// The person's node poses per frame, placed for d_C.
    pub expert: Vec<Vec<Isometry3<f64>>>,
    /// The retargeted robot configuration per frame (for reference state initialisation).
    pub robot: Vec<Configuration>,
    /// Frames in one cycle of the clip: reset phases are drawn from 0..cycle_steps.
    pub cycle_steps: usize,
    /// The retargeted robot's velocity per frame (central differences), for resets that start
    /// moving with the reference.
    pub velocity: Vec<Velocity>,
    /// Whether the clip loops ("wrap"): a clip that does not ends its episodes at its last frame.
    pub looping: bool,
}

/// A robot velocity: base (world frame) and joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Velocity {
    /// Base linear velocity, m/s.
    pub linear: Vector3<f64>,
    /// Base angular velocity, rad/s.
    pub angular: Vector3<f64>,
    /// Joint velocities, rad/s, configuration order.
    pub joints: Vec<f64>,
}

/// Central differences of `frames` sampled at `rate` (one-sided at the ends).
fn velocities(frames: &[Configuration], rate: f64) -> Vec<Velocity> {
    let last = frames.len().saturating_sub(1);
    (0..frames.len())
        .map(|k| {
            let (a, b) = (&frames[k.saturating_sub(1)], &frames[(k + 1).min(last)]);
            let span = ((k + 1).min(last) - k.saturating_sub(1)).max(1) as f64 / rate;
            Velocity {
                linear: (b.base.translation.vector - a.base.translation.vector) / span,
                angular: (b.base.rotation * a.base.rotation.inverse()).scaled_axis() / span,
                joints: b
                    .q
                    .iter()
                    .zip(&a.q)
                    .map(|(qb, qa)| (qb - qa) / span)
                    .collect(),
            }
        })
        .collect()
}

impl Reference {
    /// Calibrates `motion` to `robot`, samples `frames` control steps and retargets them.
    pub fn build(
        motion: &Motion,
        robot: KinematicModel,
        rc: &RetargetingConfig,
        rate: f64,
        frames: usize,
    ) -> Result<Self> {
        let calibration = Calibration::new(motion, robot, &rc.correspondence, &rc.calibration)?;
        Self::with_calibration(motion, calibration, rc, rate, frames)
    }

    /// Samples `frames` control steps of `motion` and retargets them with a calibration already
    /// made (the library's one, [`Calibration::for_clip`]).
    pub fn with_calibration(
        motion: &Motion,
        calibration: Calibration,
        rc: &RetargetingConfig,
        rate: f64,
        frames: usize,
    ) -> Result<Self> {
        let duration = (frames.max(1) - 1) as f64 / rate;
        let trajectory =
            Retargeter::new(&calibration, rc.retarget.clone())?.run(motion, rate, duration)?;
        let people = motion.resample(rate, duration)?;
        let mut fk = ForwardKinematics::new(calibration.human.model());
        let expert = people
            .iter()
            .map(|p| {
                let mut poses = Vec::new();
                calibration.expert_poses(p, &mut fk, &mut poses);
                poses
            })
            .collect();
        let robot: Vec<Configuration> = (0..trajectory.len())
            .map(|k| trajectory.configuration(k))
            .collect();
        let cycle_steps = ((motion.duration() * rate).round() as usize).max(1);
        let velocity = velocities(&robot, rate);
        Ok(Self {
            calibration,
            rate,
            expert,
            robot,
            cycle_steps,
            velocity,
            looping: motion.cycle_offset.is_some(),
        })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.expert.len()
    }
    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.expert.is_empty()
    }
}
