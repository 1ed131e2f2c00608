//! `kinecorr retarget`: a human clip to robot joint trajectories by minimising d_C per frame.

use kinecorr_config::TomlConfig;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Calibration, Retargeter, RetargetingConfig};
use serde::Serialize;

use crate::embodiment_file::{self, Source};

/// Arguments of `kinecorr retarget`.
#[derive(clap::Args, Debug)]
pub struct RetargetArgs {
    /// The motion: a BVH file or a DeepMimic motion. Default: the downloaded default walk
    /// ($KINECORR_MOTION_DIR or ~/.cache/kinecorr/data/deepmimic).
    #[arg(long)]
    motion: Option<PathBuf>,
    /// Skeleton URDF of a DeepMimic motion (default: humanoid.urdf beside it).
    #[arg(long)]
    skeleton: Option<PathBuf>,
    /// The robot's URDF [default: the built-in configs/robots/h1.urdf].
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Retargeting configuration (TOML: correspondence, calibration, retarget, bvh) [default:
    /// the built-in configs/retarget.toml].
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output rate in Hz (the control rate).
    #[arg(long, default_value_t = 50.0)]
    rate: f64,
    /// Seconds to produce; looping clips tile. Default: the clip's length.
    #[arg(long)]
    duration: Option<f64>,
    /// Where to write the trajectory (JSON, see docs/motion.md).
    #[arg(long)]
    out: PathBuf,
    /// Also write node positions per frame (person and robot, with edges and X*) for pictures.
    #[arg(long)]
    poses_out: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    bvh: crate::bvh_args::BvhArgs,
}

#[derive(Serialize)]
struct Body<'a> {
    name: &'a str,
    nodes: &'a [String],
    edges: &'a [[usize; 2]],
    rest: Vec<[f64; 3]>,
    frames: Vec<Vec<[f64; 3]>>,
}

#[derive(Serialize)]
struct Poses<'a> {
    rate_hz: f64,
    expert: Body<'a>,
    learner: Body<'a>,
    /// X* as (expert node, learner node).
    pairs: &'a [(usize, usize)],
}

fn positions(poses: &[nalgebra::Isometry3<f64>]) -> Vec<[f64; 3]> {
    poses.iter().map(|p| p.translation.vector.into()).collect()
}

/// Node positions of person and robot at rest and per frame, for `kinecorr_training.draw`.
fn write_poses(
    path: &Path,
    calibration: &Calibration,
    motion: &kinecorr_motion::Motion,
    trajectory: &kinecorr_motion::Trajectory,
    rate: f64,
    duration: f64,
) -> Result<()> {
    let people = motion.resample(rate, duration)?;
    let mut expert_frames = Vec::with_capacity(people.len());
    let mut learner_frames = Vec::with_capacity(people.len());
    for (k, person) in people.iter().enumerate() {
        expert_frames.push(positions(&calibration.expert_graph(person)?.poses));
        learner_frames.push(positions(
            &calibration.robot.graph(&trajectory.configuration(k))?.poses,
        ));
    }
    let (h, r) = (&calibration.human, &calibration.robot);
    let poses = Poses {
        rate_hz: rate,
        expert: Body {
            name: &motion.name,
            nodes: &h.topology().names,
            edges: &h.topology().edges,
            rest: positions(&calibration.expert_graph(&motion.rest)?.poses),
            frames: expert_frames,
        },
        learner: Body {
            name: r.model().name(),
            nodes: &r.topology().names,
            edges: &r.topology().edges,
            rest: positions(&r.graph(&calibration.robot_rest)?.poses),
            frames: learner_frames,
        },
        pairs: &calibration.correspondence().pairs,
    };
    std::fs::write(path, serde_json::to_string(&poses)?)
        .with_context(|| format!("writing {}", path.display()))
}

#[derive(Serialize)]
struct Pair<'a> {
    expert: &'a str,
    learner: &'a str,
}

#[derive(Serialize)]
struct Report<'a> {
    frames: usize,
    rate_hz: f64,
    duration_s: f64,
    scale: f64,
    pairs: Vec<Pair<'a>>,
    residual_cm_mean: f64,
    residual_cm_max: f64,
    frames_per_second: f64,
    out: &'a Path,
}

/// The default walk's folder: `$KINECORR_MOTION_DIR`, else the cache.
pub fn default_motion_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("KINECORR_MOTION_DIR") {
        return d.into();
    }
    let cache = std::env::var_os("KINECORR_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default()).join(".cache/kinecorr")
        });
    cache.join("data/deepmimic")
}

pub fn run(args: &RetargetArgs) -> Result<()> {
    let (text, cfg_origin) =
        crate::builtin::read(args.config.as_deref(), &crate::builtin::RETARGET)?;
    let cfg = RetargetingConfig::from_toml_str(&text, &cfg_origin)?;
    let bvh = args.bvh.apply(cfg.bvh)?;
    let motion_path = match &args.motion {
        Some(p) => p.clone(),
        None => {
            let p = default_motion_dir().join("humanoid3d_walk.txt");
            if !p.exists() {
                bail!(
                    "the default walk is not downloaded ({} is missing): run `python3 scripts/fetch_motion.py ~/.cache/kinecorr/data` (scripts/demo.sh and scripts/test.sh do it)",
                    p.display()
                );
            }
            p
        }
    };
    let Source::Motion(motion) =
        embodiment_file::read(&motion_path, args.skeleton.as_deref(), &bvh)?
    else {
        bail!(
            "{} is a robot description; retarget takes a motion (BVH or DeepMimic)",
            motion_path.display()
        );
    };
    let (text, robot_origin) = crate::builtin::read(args.robot.as_deref(), &crate::builtin::H1)?;
    let robot = KinematicModel::from_urdf_str(&text, &robot_origin)?;
    let calibration = Calibration::new(&motion, robot, &cfg.correspondence, &cfg.calibration)?;
    let mut retargeter = Retargeter::new(&calibration, cfg.retarget.clone())?;
    let duration = args.duration.unwrap_or_else(|| motion.duration());
    let start = Instant::now();
    let trajectory = retargeter.run(&motion, args.rate, duration)?;
    let seconds = start.elapsed().as_secs_f64();
    trajectory.save(&args.out)?;
    if let Some(p) = &args.poses_out {
        write_poses(p, &calibration, &motion, &trajectory, args.rate, duration)?;
    }
    let n = trajectory.len();
    let mean = trajectory.residual_cm.iter().sum::<f64>() / n as f64;
    let max = trajectory.residual_cm.iter().copied().fold(0.0, f64::max);
    let pairs: Vec<Pair> = calibration
        .named_pairs()
        .into_iter()
        .map(|(expert, learner)| Pair { expert, learner })
        .collect();
    let report = Report {
        frames: n,
        rate_hz: args.rate,
        duration_s: duration,
        scale: calibration.scale,
        pairs,
        residual_cm_mean: mean,
        residual_cm_max: max,
        frames_per_second: n as f64 / seconds,
        out: &args.out,
    };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "motion:  {} ({} frames at {:.1} Hz{})",
        motion.name,
        motion.frames.len(),
        1.0 / motion.frame_time,
        if motion.cycle_offset.is_some() {
            ", looping"
        } else {
            ""
        }
    );
    println!(
        "robot:   {} from {}",
        calibration.robot.model().name(),
        robot_origin
    );
    println!("scale:   {:.4} (person to robot)", calibration.scale);
    println!("X* at rest:");
    for p in &report.pairs {
        println!("  {:<18} -> {}", p.expert, p.learner);
    }
    println!(
        "wrote {} frames ({:.2} s at {} Hz) to {}",
        n,
        duration,
        args.rate,
        args.out.display()
    );
    println!("residual (mean matched-node distance): mean {mean:.2} cm, max {max:.2} cm");
    println!("speed: {:.0} frames/s", report.frames_per_second);
    Ok(())
}
