//! How long a retargeted reference stands up with no policy: its joint targets played under the
//! task's PD (a zero residual) from evenly spaced starts in its cycle, ended by falls only, as the
//! pinned evaluation plays a policy. A reference that falls within a second is one the policy
//! must first learn to undo.

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig};

use crate::batch::BatchEnv;
use crate::config::{ActionOffset, RandomizationConfig, ResetPhase, TaskConfig};
use crate::error::Result;

/// Seconds each of `starts` evenly spaced starts of `motion`'s reference stays up under
/// `task`'s physics and PD, up to `seconds` (or the clip's end, for a clip that does not loop).
pub fn reference_survival(
    task: &TaskConfig,
    motion: &Motion,
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    retargeting: &RetargetingConfig,
    starts: usize,
    seconds: f64,
) -> Result<Vec<f64>> {
    let mut cfg = task.clone();
    cfg.action_offset = ActionOffset::Reference;
    cfg.reset_phase = ResetPhase::Spread;
    cfg.reset_joint_noise = 0.0;
    cfg.randomization = RandomizationConfig::default();
    cfg.termination.max_d_c = None;
    cfg.episode_length_s = seconds;
    cfg.clips.clear();
    let dt = cfg.physics.control_dt();
    let steps = cfg.episode_steps();
    let mut batch = BatchEnv::new(
        cfg,
        motion,
        model.clone(),
        urdf.clone(),
        retargeting,
        starts,
        0,
    )?;
    let zero = vec![0.0f32; batch.action_size() * starts];
    let mut up: Vec<Option<f64>> = vec![None; starts];
    for s in 0..steps {
        let out = batch.step(&zero)?;
        for (k, t) in up.iter_mut().enumerate() {
            if t.is_none() && (out.terminated[k] || out.truncated[k]) {
                *t = Some((s + 1) as f64 * dt);
            }
        }
        if up.iter().all(Option::is_some) {
            break;
        }
    }
    Ok(up.into_iter().map(|t| t.unwrap_or(seconds)).collect())
}
