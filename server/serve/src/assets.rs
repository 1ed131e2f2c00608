//! What every session is built from: the task config (and its TOML, for a session's overrides),
//! the calibrated clip library, the robot and the retargeting settings.

use std::sync::Arc;

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig};
use kinecorr_task::reference::Ground;
use kinecorr_task::{BatchEnv, Library, TaskConfig};

use crate::error::{Error, Result};

/// What every session is built from.
pub struct Assets {
    /// The task config sessions start from.
    pub task: TaskConfig,
    /// The task config as TOML, for per-session overrides.
    pub task_toml: toml::Table,
    /// The clips sessions imitate (the first is the default), sharing one calibration.
    pub library: Arc<Library>,
    /// The robot.
    pub model: KinematicModel,
    /// The robot's URDF.
    pub urdf: urdf_rs::Robot,
    /// Calibration and retargeting settings.
    pub retargeting: RetargetingConfig,
}

impl Assets {
    /// The task config with `overrides` (TOML, as an `Open` carries them) merged over it.
    pub fn task_with(&self, overrides: &str) -> std::result::Result<TaskConfig, String> {
        if overrides.trim().is_empty() {
            return Ok(self.task.clone());
        }
        let over: toml::Table =
            toml::from_str(overrides).map_err(|e| format!("task_overrides is not TOML: {e}"))?;
        let mut merged = self.task_toml.clone();
        merge(&mut merged, over);
        TaskConfig::from_toml_str(
            &toml::to_string(&merged).unwrap_or_default(),
            "task_overrides",
        )
        .map_err(|e| e.to_string())
    }

    /// A batch of `num_envs` as a session with `overrides` would get one (its references built
    /// here, not cached): what `kinecorr contract` reads the task off.
    pub fn batch(&self, overrides: &str, num_envs: usize, seed: u64) -> Result<BatchEnv> {
        let task = self.task_with(overrides).map_err(Error::Overrides)?;
        let clips = BatchEnv::build_clips(&task, &self.library, &self.retargeting)?;
        Ok(BatchEnv::with_clips(
            task,
            clips,
            self.model.clone(),
            self.urdf.clone(),
            &self.retargeting,
            num_envs,
            seed,
        )?)
    }

    /// Parses and checks the task config and retargeting settings (TOML text, `origin` naming
    /// each in errors) and the robot's URDF, and calibrates the named clips (the first is the
    /// default; the others need its skeleton).
    pub fn new(
        (task_text, task_origin): (&str, &str),
        (retarget_text, retarget_origin): (&str, &str),
        (urdf_text, urdf_origin): (&str, &str),
        clips: Vec<(String, Motion)>,
    ) -> Result<Self> {
        let task = TaskConfig::from_toml_str(task_text, task_origin)?;
        let task_toml: toml::Table = kinecorr_config::parse(task_text, task_origin)?;
        let retargeting = RetargetingConfig::from_toml_str(retarget_text, retarget_origin)?;
        let (urdf, warning) =
            kinecorr_correspondence::kinematics::read_urdf(urdf_text, urdf_origin)?;
        if let Some(w) = warning {
            tracing::warn!("{w}");
        }
        let model = KinematicModel::from_urdf(&urdf, urdf_origin)?;
        // References hold the robot's feet on the ground where the person's are planted, by
        // the served task's feet (a session's own `physics.ground_contact` does not change them).
        let ground = Ground::new(&model, &urdf, &task.physics.ground_contact);
        let library = Arc::new(Library::new(clips, &model, &retargeting)?.with_ground(ground));
        // The served config must name served clips.
        library.select(&task)?;
        Ok(Self {
            task,
            task_toml,
            library,
            model,
            urdf,
            retargeting,
        })
    }
}

/// `over`'s keys laid over `base`'s, tables merged key by key.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
