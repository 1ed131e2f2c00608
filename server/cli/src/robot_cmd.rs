//! `kinecorr robot inspect URDF`: what the task derives from a robot's URDF when no config names
//! it (`kinecorr_task::derive`), and why; and the layering `serve` and `retarget` use: for a
//! robot other than the built-in H1, the derived keys under the given config (each key written
//! there wins) or over the built-in one (whose keys are H1's).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use kinecorr_correspondence::KinematicModel;
use kinecorr_task::derive::{self, Derived};

use crate::builtin;
use crate::embodiment_file;

/// Arguments of `kinecorr robot`.
#[derive(clap::Args, Debug)]
pub struct RobotArgs {
    #[command(subcommand)]
    command: RobotCommand,
}

#[derive(clap::Subcommand, Debug)]
enum RobotCommand {
    /// Print what the task derives from a humanoid's URDF (legs, rest pose, pelvis and fall
    /// heights, ground contacts, PD gains), why, and the config lines that would override it.
    Inspect(InspectArgs),
}

#[derive(clap::Args, Debug)]
struct InspectArgs {
    /// The robot's URDF.
    urdf: PathBuf,
    /// A folder holding the packages its `package://` mesh names point into (repeatable).
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &RobotArgs) -> Result<()> {
    let RobotCommand::Inspect(a) = &args.command;
    let (text, origin) = builtin::read(Some(&a.urdf), &builtin::H1)?;
    let derived = derived_for(&text, &origin, &a.urdf, &a.package_path)?;
    if a.json {
        let (task, retarget) = derived.config_lines();
        let legs: Vec<_> = derived
            .legs
            .iter()
            .map(|l| {
                serde_json::json!({
                    "joints": l.joints, "hip": l.hip, "knee": l.knee, "ankle": l.ankle, "feet": l.feet,
                })
            })
            .collect();
        let gains: serde_json::Map<String, serde_json::Value> = derived
            .gains
            .iter()
            .map(|(k, g)| (k.clone(), serde_json::json!({"kp": g.kp, "kd": g.kd})))
            .collect();
        let out = serde_json::json!({
            "robot": origin,
            "legs": legs,
            "rest": derived.rest,
            "hip_share": derived.hip_share,
            "com_ahead": derived.com_ahead,
            "sole_tilt": derived.sole_tilt,
            "base_height": derived.base_height,
            "min_base_height": derived.min_base_height,
            "gains": gains,
            "task_config": task,
            "retarget_config": retarget,
        });
        return crate::stdout::print(&format!("{}\n", serde_json::to_string_pretty(&out)?));
    }
    crate::stdout::print(&report(&origin, &derived)?)
}

fn report(origin: &str, d: &Derived) -> Result<String> {
    let (task, retarget) = d.config_lines();
    let mut s = String::new();
    writeln!(
        s,
        "robot {origin}: derived from the URDF alone (no name read)"
    )?;
    for (leg, side) in d.legs.iter().zip(["left", "right"]) {
        writeln!(
            s,
            "{side} leg (the body plan's): {}\n  knee {} (its range folds one way about the lateral axis), hip pitch {}, ankle pitch {} (axes parallel to the knee's)\n  feet (links from the ankle pitch down, with collision shapes; they touch the ground): {}",
            leg.joints.join(", "),
            leg.knee,
            leg.hip,
            leg.ankle,
            leg.feet.join(", ")
        )?;
    }
    writeln!(
        s,
        "rest pose: knees bent {} rad, the hip pitch taking {:.0}% of the bend and the ankle the rest, so the soles keep their zero-pose level (tilt {:.2} deg) and the centre of mass stands {:.1} mm ahead of the feet's",
        derive::KNEE_BEND,
        100.0 * d.hip_share,
        d.sole_tilt.to_degrees(),
        1000.0 * d.com_ahead
    )?;
    for (name, v) in &d.rest {
        writeln!(s, "  {name} = {v:.4}")?;
    }
    writeln!(
        s,
        "pelvis height {:.4} m (the feet's lowest collision point on the ground); a fall below {:.4} m ({} of it)",
        d.base_height,
        d.min_base_height,
        derive::FALL_FRACTION
    )?;
    writeln!(
        s,
        "gains: kp = the effort limit / {} rad, and for a leg joint at least {} x the m g l it holds in double stance and its rest torque / {} rad; kd = kp x {} s",
        derive::SATURATION,
        derive::STANCE_MARGIN,
        derive::MAX_SAG,
        derive::DAMPING_TIME
    )?;
    for (name, g) in &d.gains {
        writeln!(s, "  {name:<28} kp {:>8.1}  kd {:>6.2}", g.kp, g.kd)?;
    }
    writeln!(
        s,
        "\n# The same as config lines: a key written in a file given with --config (task) or\n# --retarget-config overrides its derived value; [physics.gains] and\n# [calibration.robot_rest] are replaced whole.\n# --config\n{task}\n# --retarget-config\n{retarget}"
    )?;
    Ok(s)
}

/// Derives a robot's facts from its URDF text (meshes resolved against `file`'s folders and
/// `package_path`).
fn derived_for(text: &str, origin: &str, file: &Path, package_path: &[PathBuf]) -> Result<Derived> {
    let (mut urdf, warning) = kinecorr_correspondence::kinematics::read_urdf(text, origin)?;
    if let Some(w) = warning {
        tracing::warn!("{w}");
    }
    embodiment_file::resolve_meshes(&mut urdf, file, package_path, "robot")?;
    let model = KinematicModel::from_urdf(&urdf, origin)?;
    derive::derive(&model, &urdf).with_context(|| {
        format!(
            "{origin}: what the task needs could not be derived from the URDF (give --config and --retarget-config files that name it)"
        )
    })
}

/// The task and retargeting configs (text, origin) for a robot: the files given, or the built-in
/// ones; for a robot file other than the built-in H1, with what its URDF gives derived under
/// (a file given) or over (a built-in file) them. H1's shipped configs stay its override.
pub struct RobotConfigs {
    /// The task config.
    pub task: (String, String),
    /// The retargeting config.
    pub retarget: (String, String),
    /// What was derived, if anything.
    pub derived: Option<Derived>,
}

///
/// With `need_task` false (retargeting, which reads the task config for the feet only), a robot
/// nothing can be derived for keeps a retargeting file given as it is.
pub fn configs(
    task: Option<&Path>,
    retarget: Option<&Path>,
    robot: Option<&Path>,
    package_path: &[PathBuf],
    need_task: bool,
) -> Result<RobotConfigs> {
    let task_file = builtin::read(task, &builtin::TASK)?;
    let retarget_file = builtin::read(retarget, &builtin::RETARGET)?;
    let Some(file) = robot else {
        return Ok(RobotConfigs {
            task: task_file,
            retarget: retarget_file,
            derived: None,
        });
    };
    let (text, origin) = builtin::read(Some(file), &builtin::H1)?;
    if text == builtin::H1.text {
        return Ok(RobotConfigs {
            task: task_file,
            retarget: retarget_file,
            derived: None,
        });
    }
    let derived = match derived_for(&text, &origin, file, package_path) {
        Ok(d) => d,
        // The files needed given: they say what the task needs, nothing is derived.
        Err(e) if (task.is_some() || !need_task) && retarget.is_some() => {
            tracing::info!("{e:#}; the configs given are used as they are");
            return Ok(RobotConfigs {
                task: task_file,
                retarget: retarget_file,
                derived: None,
            });
        }
        Err(e) => return Err(e),
    };
    let layered = |(text, name): (String, String),
                   given: bool,
                   keys: toml::Table|
     -> Result<(String, String)> {
        let table: toml::Table = kinecorr_config::parse(&text, &name)?;
        let out = if given {
            derive::layer(&keys, &table)
        } else {
            derive::layer(&table, &keys)
        };
        Ok((
            toml::to_string(&out)?,
            format!("{name} with what {origin} gives derived (kinecorr robot inspect)"),
        ))
    };
    Ok(RobotConfigs {
        task: layered(task_file, task.is_some(), derived.task_toml())?,
        retarget: layered(retarget_file, retarget.is_some(), derived.retarget_toml())?,
        derived: Some(derived),
    })
}
