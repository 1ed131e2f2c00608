//! `kinecorr retarget`: a human clip to robot joint trajectories by minimising d_C per frame.

use kinecorr_config::TomlConfig;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Calibration, Motion, Plausibility, Retargeter, RetargetingConfig};
use serde::Serialize;

use crate::embodiment_file::{self, Source};

/// Arguments of `kinecorr retarget`.
#[derive(clap::Args, Debug)]
pub struct RetargetArgs {
    /// The motion: a BVH file or a DeepMimic motion. Given a folder of them or several
    /// (repeatable), a library as `serve` reads it: the first clip calibrates the others of its
    /// skeleton, and `--out` is a folder (one trajectory per clip and `summary.json`). Default:
    /// the default walk ($KINECORR_MOTION_DIR, or downloaded once into
    /// ~/.cache/kinecorr/data/deepmimic: `kinecorr fetch`).
    #[arg(long)]
    motion: Vec<PathBuf>,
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
    /// Where to write the trajectory (JSON, see docs/motion.md); a folder for a folder of clips.
    #[arg(long)]
    out: PathBuf,
    /// Link-name patterns of the feet, for the plausibility figures (repeatable) [default: the
    /// built-in task's physics.ground_contact, or for another robot the feet derived from its
    /// URDF].
    #[arg(long)]
    feet: Vec<String>,
    /// A folder holding the packages the robot's `package://` mesh names point into
    /// (repeatable; before ROS_PACKAGE_PATH and the URDF's own folders).
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Also write node positions per frame (person and robot, with edges and X*) for pictures.
    #[arg(long)]
    poses_out: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Skip the quality report's open-loop survival (the reference played under the task's PD
    /// from 16 starts, about a second per clip).
    #[arg(long)]
    no_survival: bool,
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
struct Pair {
    expert: String,
    learner: String,
}

/// One clip's retargeting: what `--json` prints and `summary.json` holds per clip.
#[derive(Serialize)]
struct Report {
    clip: String,
    source: String,
    looping: bool,
    frames: usize,
    rate_hz: f64,
    duration_s: f64,
    scale: f64,
    /// "own" (calibrated at its rest pose) or "shared" (the folder's first clip's X* and scale).
    calibration: &'static str,
    pairs: Vec<Pair>,
    residual_cm_mean: f64,
    residual_cm_max: f64,
    #[serde(flatten)]
    plausibility: Plausibility,
    /// Foot skate, stance penetration and float, joint ranges and speeds, jerk, flags.
    quality: kinecorr_motion::Quality,
    /// What the loader assumed (BVH unit and up axis).
    notes: Vec<String>,
    frames_per_second: f64,
    out: PathBuf,
}

/// The robot, its URDF and what retargeting needs of the command line.
struct Setup {
    cfg: RetargetingConfig,
    model: KinematicModel,
    origin: String,
    feet: Vec<String>,
    /// Its collision shapes for the figures (meshes as hulls where their files resolve).
    shapes: Arc<kinecorr_motion::Shapes>,
    /// The task (its physics and PD) and the URDF with its meshes resolved, for the survival;
    /// None where the meshes do not resolve.
    task: Option<(kinecorr_task::TaskConfig, urdf_rs::Robot)>,
    /// The URDF with its meshes resolved, for the self-collision count (None where they do not).
    resolved: Option<urdf_rs::Robot>,
}

/// Frames of `trajectory` in which two of the robot's links that are apart at its rest pose
/// (and more than one moving joint apart) are inside each other by more than
/// `quality.self_collision_mm`, and the deepest overlap (mm): the URDF's collision shapes, meshes
/// as their hulls (`kinecorr_sim::Clearance`).
fn self_collision(
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    calibration: &Calibration,
    trajectory: &kinecorr_motion::Trajectory,
    quality: &kinecorr_motion::QualityConfig,
) -> Result<(usize, f64)> {
    let mut fk = kinecorr_correspondence::ForwardKinematics::new(model);
    fk.update(model, &calibration.robot_rest);
    let clearance = kinecorr_sim::Clearance::new(model, urdf, 1, &[])
        .map_err(anyhow::Error::msg)?
        .without_pairs_touching_at(&fk.link_poses);
    let (mut frames, mut deepest) = (0, 0.0f64);
    for k in 0..trajectory.len() {
        fk.update(model, &trajectory.configuration(k));
        let own = clearance.distances(&fk.link_poses).1;
        if -own * 1000.0 > quality.self_collision_mm {
            frames += 1;
        }
        deepest = deepest.max(-own * 1000.0);
    }
    Ok((frames, deepest.max(0.0)))
}

/// Starts and the longest time of the survival figure (the pinned evaluation's).
const SURVIVAL_STARTS: usize = 16;
const SURVIVAL_SECONDS: f64 = 20.0;

/// The robot's collision shapes for the plausibility and quality figures: its primitives, and
/// its meshes' hulls where their files resolve (else those links count by their origin, said).
/// Also the URDF with its meshes resolved (None where they do not resolve).
fn robot_shapes(
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    file: Option<&Path>,
    package_path: &[PathBuf],
) -> (Arc<kinecorr_motion::Shapes>, Option<urdf_rs::Robot>) {
    let Some(file) = file else {
        return (
            Arc::new(kinecorr_motion::Shapes::new(model, urdf)),
            Some(urdf.clone()),
        );
    };
    let mut resolved = urdf.clone();
    if let Err(e) = embodiment_file::resolve_meshes(&mut resolved, file, package_path, "robot") {
        eprintln!(
            "kinecorr: warning: {e:#}; links whose collisions are meshes count by their origin in the figures and the contact terms, and the reference's survival is not measured"
        );
        return (Arc::new(kinecorr_motion::Shapes::new(model, urdf)), None);
    }
    let shapes = kinecorr_task::reference::Ground::new(model, &resolved, &[]).shapes;
    (shapes, Some(resolved))
}

/// Retargets one clip with `calibration` and writes its trajectory to `out`.
fn retarget(
    args: &RetargetArgs,
    setup: &Setup,
    (name, motion): (&str, &Motion),
    (calibration, shared): (&Calibration, bool),
    out: &Path,
) -> Result<Report> {
    let duration = args.duration.unwrap_or_else(|| motion.duration());
    let people = motion.resample(args.rate, duration)?;
    let contacts = calibration.foot_contacts(
        &people,
        args.rate,
        &setup.feet,
        setup.shapes.clone(),
        &setup.cfg.quality,
    )?;
    let mut retargeter =
        Retargeter::new(calibration, setup.cfg.retarget.clone())?.with_contacts(contacts);
    let start = Instant::now();
    let trajectory = retargeter.run(motion, args.rate, duration)?;
    let seconds = start.elapsed().as_secs_f64();
    trajectory.save(out)?;
    if let Some(p) = &args.poses_out {
        write_poses(p, calibration, motion, &trajectory, args.rate, duration)?;
    }
    let n = trajectory.len();
    let (person_feet, robot_feet) = calibration.feet(&people, &setup.feet)?;
    let mut quality = kinecorr_motion::quality(
        &trajectory,
        &setup.model,
        &setup.shapes,
        &person_feet,
        &robot_feet,
        &setup.cfg.quality,
    );
    if let Some(urdf) = &setup.resolved {
        let (frames, deepest) = self_collision(
            &setup.model,
            urdf,
            calibration,
            &trajectory,
            &setup.cfg.quality,
        )?;
        quality = quality.with_self_collision(frames, deepest, &setup.cfg.quality);
    }
    if let Some((task, urdf)) = &setup.task {
        let up = kinecorr_task::survival::reference_survival(
            task,
            motion,
            &setup.model,
            urdf,
            &setup.cfg,
            SURVIVAL_STARTS,
            SURVIVAL_SECONDS,
        )?;
        quality = quality.with_survival(&up, &setup.cfg.quality);
    }
    Ok(Report {
        clip: name.to_owned(),
        source: motion.name.clone(),
        looping: motion.cycle_offset.is_some(),
        frames: n,
        rate_hz: args.rate,
        duration_s: duration,
        scale: calibration.place.scale,
        calibration: if shared { "shared" } else { "own" },
        pairs: calibration
            .named_pairs()
            .into_iter()
            .map(|(a, b)| Pair {
                expert: a.to_owned(),
                learner: b.to_owned(),
            })
            .collect(),
        residual_cm_mean: trajectory.residual_cm.iter().sum::<f64>() / n as f64,
        residual_cm_max: trajectory.residual_cm.iter().copied().fold(0.0, f64::max),
        plausibility: kinecorr_motion::plausibility(
            &trajectory,
            &setup.model,
            &setup.shapes,
            &setup.feet,
        ),
        quality,
        notes: motion
            .notes
            .iter()
            .chain(&calibration.notes)
            .cloned()
            .collect(),
        frames_per_second: n as f64 / seconds,
        out: out.to_owned(),
    })
}

pub fn run(args: &RetargetArgs) -> Result<()> {
    // For a robot other than the built-in H1, what its URDF gives is derived where no config
    // names it (calibration leg, rest pose, pelvis height; the feet).
    let configs = crate::robot_cmd::configs(
        None,
        args.config.as_deref(),
        args.robot.as_deref(),
        &args.package_path,
        false,
    )?;
    let (text, cfg_origin) = &configs.retarget;
    let mut cfg = RetargetingConfig::from_toml_str(text, cfg_origin)?;
    cfg.bvh = args.bvh.apply(cfg.bvh)?;
    let motion_path = match args.motion.as_slice() {
        [p] => p.clone(),
        [] => crate::fetch_cmd::default_motion_dir_fetched()?.join("humanoid3d_walk.txt"),
        _ => PathBuf::new(),
    };
    let (text, origin) = crate::builtin::read(args.robot.as_deref(), &crate::builtin::H1)?;
    let (urdf, warning) = kinecorr_correspondence::kinematics::read_urdf(&text, &origin)?;
    if let Some(w) = warning {
        eprintln!("kinecorr: warning: {w}");
    }
    let model = KinematicModel::from_urdf(&urdf, &origin)?;
    let task = {
        let (text, origin) = &configs.task;
        kinecorr_task::TaskConfig::from_toml_str(text, origin)?
    };
    let feet = if args.feet.is_empty() {
        task.physics.ground_contact.clone()
    } else {
        args.feet.clone()
    };
    let (shapes, simulated) =
        robot_shapes(&model, &urdf, args.robot.as_deref(), &args.package_path);
    let setup = Setup {
        cfg,
        model,
        origin,
        feet,
        shapes,
        resolved: simulated.clone(),
        task: simulated.filter(|_| !args.no_survival).map(|u| (task, u)),
    };
    if args.motion.len() > 1 || motion_path.is_dir() {
        return run_library(args, &setup);
    }
    let Source::Motion(motion) =
        embodiment_file::read(&motion_path, args.skeleton.as_deref(), &setup.cfg.bvh)?
    else {
        bail!(
            "{} is a robot description; retarget takes a motion (BVH or DeepMimic)",
            motion_path.display()
        );
    };
    let calibration = calibrate(&setup, &motion)?;
    for note in &calibration.notes {
        eprintln!("kinecorr: {note}");
    }
    let name = stem(&motion_path);
    let report = retarget(
        args,
        &setup,
        (&name, &motion),
        (&calibration, false),
        &args.out,
    )?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    print_report(args, &setup, &motion, &calibration, &report);
    Ok(())
}

/// The human-readable report of one retargeted clip: X*, the files written, the residual, the
/// plausibility and quality figures and the flags.
fn print_report(
    args: &RetargetArgs,
    setup: &Setup,
    motion: &Motion,
    calibration: &Calibration,
    report: &Report,
) {
    println!(
        "motion:  {} ({} frames at {:.1} Hz{})",
        motion.name,
        motion.frames.len(),
        1.0 / motion.frame_time,
        if report.looping { ", looping" } else { "" }
    );
    println!(
        "robot:   {} from {}",
        calibration.robot.model().name(),
        setup.origin
    );
    println!("scale:   {:.4} (person to robot)", calibration.place.scale);
    println!("X* at rest:");
    for p in &report.pairs {
        println!("  {:<18} -> {}", p.expert, p.learner);
    }
    println!(
        "wrote {} frames ({:.2} s at {} Hz) to {}",
        report.frames,
        report.duration_s,
        args.rate,
        args.out.display()
    );
    println!(
        "residual (mean matched-node distance): mean {:.2} cm, max {:.2} cm",
        report.residual_cm_mean, report.residual_cm_max
    );
    let p = &report.plausibility;
    println!(
        "plausibility: root height {:.2} to {:.2} m (mean {:.2}); feet {:.3} to {:.3} m above the ground; deepest penetration {:.1} cm ({} frames past 1 cm); {} frames with both feet above 5 cm",
        p.root_height_m[0],
        p.root_height_m[2],
        p.root_height_m[1],
        p.foot_height_m[0],
        p.foot_height_m[1],
        p.penetration_cm_max,
        p.frames_penetrating,
        p.frames_airborne
    );
    let q = &report.quality;
    println!(
        "quality: {} and {} stance frames (left, right); foot skate {:.2} cm median, {:.2} cm 95th percentile per stance frame; stance foot {:.1} mm deepest, {:.1} mm median and {:.1} mm most above the ground; {} frames past a joint range, {} past a joint speed; jerk {:.0} rad/s^3 RMS",
        q.stance_frames[0],
        q.stance_frames[1],
        q.skate_cm[0],
        q.skate_cm[1],
        q.stance_penetration_mm,
        q.stance_float_mm[0],
        q.stance_float_mm[1],
        q.joint_limit_frames,
        q.joint_speed_frames,
        q.jerk_rms
    );
    if let Some([median, shortest]) = q.survival_s {
        println!(
            "  the reference alone under the task's PD ({SURVIVAL_STARTS} evenly spaced starts, falls only): up {median:.2} s median, {shortest:.2} s the shortest"
        );
    }
    for flag in &q.flags {
        println!("  flagged: {flag}");
    }
    println!("speed: {:.0} frames/s", report.frames_per_second);
}

fn calibrate(setup: &Setup, motion: &Motion) -> Result<Calibration> {
    Ok(Calibration::new(
        motion,
        setup.model.clone(),
        &setup.cfg.correspondence,
        &setup.cfg.calibration,
    )?)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Every clip of `--motion` (files and folders): the first calibrates the rest that share its
/// skeleton (as `serve` does); one of another skeleton is calibrated at its own rest pose.
/// Writes one trajectory per clip and `summary.json` into `--out`, and prints the table.
fn run_library(args: &RetargetArgs, setup: &Setup) -> Result<()> {
    if args.poses_out.is_some() {
        bail!("--poses-out takes one clip; retarget a single file for pictures");
    }
    let clips =
        embodiment_file::read_clips(&args.motion, args.skeleton.as_deref(), &setup.cfg.bvh)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating the folder {}", args.out.display()))?;
    let first = calibrate(setup, &clips[0].1)?;
    let mut reports = Vec::with_capacity(clips.len());
    for (k, (name, motion)) in clips.iter().enumerate() {
        let (calibration, shared) = match first.for_clip(motion) {
            Ok(c) => (c, k > 0),
            Err(_) => (calibrate(setup, motion)?, false),
        };
        let out = args.out.join(format!("{name}.json"));
        reports.push(retarget(
            args,
            setup,
            (name, motion),
            (&calibration, shared),
            &out,
        )?);
    }
    let summary = args.out.join("summary.json");
    std::fs::write(&summary, serde_json::to_string_pretty(&reports)?)
        .with_context(|| format!("writing {}", summary.display()))?;
    if args.json {
        println!("{}", serde_json::to_string(&reports)?);
        return Ok(());
    }
    println!(
        "{:<28} {:>6} {:>7} {:>9} {:>8} {:>8} {:>15} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6}",
        "clip",
        "frames",
        "loops",
        "calib",
        "res cm",
        "max cm",
        "root m",
        "feet min",
        "sink cm",
        "skate cm",
        "float mm",
        "up s",
        "flags"
    );
    for r in &reports {
        let (p, q) = (&r.plausibility, &r.quality);
        println!(
            "{:<28} {:>6} {:>7} {:>9} {:>8.2} {:>8.2} {:>6.2} to {:<5.2} {:>9.3} {:>9.1} {:>9.2} {:>9.1} {:>6} {:>6}",
            r.clip,
            r.frames,
            if r.looping { "yes" } else { "no" },
            r.calibration,
            r.residual_cm_mean,
            r.residual_cm_max,
            p.root_height_m[0],
            p.root_height_m[2],
            p.foot_height_m[0],
            p.penetration_cm_max,
            q.skate_cm[0],
            q.stance_float_mm[0],
            q.survival_s
                .map_or_else(|| "-".to_owned(), |[m, _]| format!("{m:.2}")),
            q.flags.len()
        );
    }
    for r in reports.iter().filter(|r| !r.quality.flags.is_empty()) {
        println!("{} flagged: {}", r.clip, r.quality.flags.join("; "));
    }
    println!(
        "calibrated on {} (X* and scale shared by its skeleton's clips); wrote {} trajectories and {} ({} at {} Hz)",
        clips[0].0,
        reports.len(),
        summary.display(),
        setup.origin,
        args.rate
    );
    Ok(())
}
