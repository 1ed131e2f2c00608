//! `kinecorr contract`: the deployment contract of the task as `serve` would serve it (the same
//! files, the same derivation for a robot with no config, a session's `task_overrides`): joint
//! order, PD gains and limits, rates, the action rule, the observation term by term, the
//! reference (`kinecorr_task::contract`). One JSON object on standard output or in `--out`.

use std::path::PathBuf;

use anyhow::{Context, Result};

/// Arguments of `kinecorr contract`.
#[derive(clap::Args, Debug)]
pub struct ContractArgs {
    /// Task configuration [default: the built-in configs/h1_imitation.toml].
    #[arg(long)]
    config: Option<PathBuf>,
    /// Reference calibration and retargeting [default: the built-in configs/retarget.toml].
    #[arg(long)]
    retarget_config: Option<PathBuf>,
    /// The robot [default: the built-in configs/robots/h1.urdf].
    #[arg(long)]
    robot: Option<PathBuf>,
    /// A folder holding the robot's `package://` mesh packages (repeatable).
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Clips, as `serve` takes them [default: the downloaded default walk].
    #[arg(long)]
    motion: Vec<PathBuf>,
    /// A session's task overrides (TOML), as a trainer sends them, e.g. 'action_offset = "reference"'.
    #[arg(long, default_value = "")]
    task_overrides: String,
    /// Write the contract here instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: &ContractArgs) -> Result<()> {
    let motions = if args.motion.is_empty() {
        let dir = crate::fetch_cmd::default_motion_dir_fetched()?;
        vec![dir.join("humanoid3d_walk.txt"), dir]
    } else {
        args.motion.clone()
    };
    let assets = crate::serve_cmd::load_assets(
        args.config.as_deref(),
        args.retarget_config.as_deref(),
        args.robot.as_deref(),
        &args.package_path,
        &motions,
    )?;
    let contract = assets.batch(&args.task_overrides, 1, 0)?.contract();
    let text = format!("{}\n", serde_json::to_string_pretty(&contract)?);
    match &args.out {
        Some(path) => {
            std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
        }
        None => crate::stdout::print(&text),
    }
}
