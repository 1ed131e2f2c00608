//! The reference the task imitates: the calibrated person's node poses and the retargeted robot
//! trajectory, sampled at the control rate over one cycle plus an episode plus the lookahead.

use std::sync::Arc;

use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel};
use kinecorr_motion::{Calibration, Motion, Retargeter, RetargetingConfig, Shapes};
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

/// What contact-aware retargeting needs of the robot (`kinecorr_motion::contact`): its collision
/// shapes as the ground sees them, and the link-name patterns of its feet (the task's
/// `physics.ground_contact`).
pub struct Ground {
    /// Primitives, and mesh collisions by their convex hulls (`kinecorr_sim::GroundProbe`).
    pub shapes: Arc<Shapes>,
    /// Foot link patterns (a link is a foot when its name contains one, ignoring case).
    pub feet: Vec<String>,
}

impl Ground {
    /// The shapes of `urdf` (its mesh file names resolved, as the physics reads them) for
    /// `model`, and the feet `feet`.
    pub fn new(model: &KinematicModel, urdf: &urdf_rs::Robot, feet: &[String]) -> Self {
        // Each link's shapes read once (a mesh's hull), not at every pose.
        let probes: Vec<Option<kinecorr_sim::GroundProbe>> = model
            .links()
            .iter()
            .map(|l| {
                let u = urdf.links.iter().find(|u| u.name == l.name)?;
                kinecorr_sim::GroundProbe::new(u).ok().flatten()
            })
            .collect();
        let shapes = Shapes::new(model, urdf).with_meshes(Box::new(move |l, pose| {
            probes[l].as_ref().map(|p| p.lowest(pose))
        }));
        Self {
            shapes: Arc::new(shapes),
            feet: feet.to_vec(),
        }
    }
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
        Self::with_calibration(motion, calibration, rc, rate, frames, None)
    }

    /// Samples `frames` control steps of `motion` and retargets them with a calibration already
    /// made (the library's one, [`Calibration::for_clip`]), with the feet held on the ground
    /// where the person's are planted when `ground` is given.
    pub fn with_calibration(
        motion: &Motion,
        calibration: Calibration,
        rc: &RetargetingConfig,
        rate: f64,
        frames: usize,
        ground: Option<&Ground>,
    ) -> Result<Self> {
        let duration = (frames.max(1) - 1) as f64 / rate;
        let people = motion.resample(rate, duration)?;
        let mut retargeter = Retargeter::new(&calibration, rc.retarget.clone())?;
        if let Some(g) = ground {
            retargeter = retargeter.with_contacts(calibration.foot_contacts(
                &people,
                rate,
                &g.feet,
                g.shapes.clone(),
                &rc.quality,
            )?);
        }
        let trajectory = retargeter.run(motion, rate, duration)?;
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
