//! The reference the task imitates: the calibrated person's node poses and the retargeted robot
//! trajectory, sampled at the control rate over one cycle plus an episode plus the lookahead.

use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel};
use kinecorr_motion::{Calibration, Motion, RetargetingConfig, Retargeter};
use nalgebra::Isometry3;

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
}

impl Reference {
    /// Calibrates `motion` to `robot`, samples `frames` control steps and retargets them.
    pub fn build(motion: &Motion, robot: KinematicModel, rc: &RetargetingConfig, rate: f64, frames: usize) -> Result<Self> {
        let calibration = Calibration::new(motion, robot, &rc.correspondence, &rc.calibration)?;
        let duration = (frames.max(1) - 1) as f64 / rate;
        let trajectory = Retargeter::new(&calibration, rc.retarget.clone())?.run(motion, rate, duration)?;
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
        let robot = (0..trajectory.len()).map(|k| trajectory.configuration(k)).collect();
        let cycle_steps = ((motion.duration() * rate).round() as usize).max(1);
        Ok(Self { calibration, rate, expert, robot, cycle_steps })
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
