//! `kinecorr contract`: the deployment contract of the task as `serve` would serve it (the same
//! files, the same derivation for a robot with no config, a session's `task_overrides`): joint
//! order, PD gains and limits, rates, the action rule, the observation term by term, the
//! reference (`kinecorr_task::contract`). One JSON object on standard output or in `--out`.

use std::path::PathBuf;

use anyhow::{Context, Result};

/// Arguments of `kinecorr contract`.
#[derive(clap::Args, Debug)]
pub struct ContractArgs {
    #[command(flatten)]
    files: crate::serve_cmd::TaskFiles,
    /// A session's task overrides (TOML), as a trainer sends them, e.g. 'action_offset = "reference"'.
    #[arg(long, default_value = "")]
    task_overrides: String,
    /// Write the contract here instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: &ContractArgs) -> Result<()> {
    let assets = args.files.assets()?;
    let contract = assets.batch(&args.task_overrides, 1, 0)?.contract();
    let text = format!("{}\n", serde_json::to_string_pretty(&contract)?);
    match &args.out {
        Some(path) => {
            std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
        }
        None => crate::stdout::print(&text),
    }
}
