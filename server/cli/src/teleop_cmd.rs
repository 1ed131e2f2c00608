//! `kinecorr teleop`: a follower arm imitating a leader over Zenoh (`docs/teleop.md`). This
//! command reads the configs and robots, builds the follower and opens the session; the
//! control loop is `kinecorr-teleop`'s. With `--leader scripted:<motion>` a built-in leader
//! publishes a Panda motion on the leader key, so the whole path is exercised.

use kinecorr_config::TomlConfig;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

use anyhow::{Context, Result, anyhow, bail};
use kinecorr_correspondence::KinematicModel;
use kinecorr_rmp::geometry::Obstacle;
use kinecorr_rmp::scripted::{self, Motion};
use kinecorr_rmp::{Follower, TeleopConfig};
use kinecorr_sim::{Clearance, ObstacleShape};
use kinecorr_teleop::report::Recorder;
use kinecorr_teleop::{Law, Teleop};
use zenoh::Wait;

/// Arguments of `kinecorr teleop`.
#[derive(clap::Args, Debug)]
pub struct TeleopArgs {
    /// Teleoperation config [default: the built-in configs/teleop.toml].
    #[arg(long)]
    config: Option<PathBuf>,
    /// A folder holding the packages that the follower's `package://` mesh names point into
    /// (repeatable; before ROS_PACKAGE_PATH and the URDF's own folders).
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Name of this teleoperation: its keys are kinecorr/teleop/<name>/{leader,follower}.
    #[arg(long, default_value = "default")]
    name: String,
    /// Zenoh endpoint to listen on (loopback unless you say otherwise).
    #[arg(long, default_value = "tcp/127.0.0.1:7450")]
    listen: String,
    /// Zenoh endpoints to connect to as well (repeatable).
    #[arg(long)]
    connect: Vec<String>,
    /// "zenoh": follow whatever leader publishes on the leader key; "scripted:<motion>"
    /// (reach, circle, pick_place, overreach): a built-in Panda leader publishes it there.
    #[arg(long, default_value = "zenoh")]
    leader: String,
    /// Publishing rate of the scripted leader, Hz.
    #[arg(long, default_value_t = 250.0)]
    leader_rate: f64,
    /// "rmp" (the correspondence RMP in RMPflow) or "ik" (the damped-least-squares baseline).
    #[arg(long, default_value = "rmp")]
    follower: String,
    /// Stop after this long, s [default: a scripted leader's motion and hold; else until Ctrl-C].
    #[arg(long)]
    duration: Option<f64>,
    /// Write cycle timings and tracking figures (JSON) here when stopping.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Also drive a simulated follower: a fixed-base rapier multibody tracking the commands
    /// with PD (its tracking error goes in the report).
    #[arg(long)]
    simulate: bool,
    /// Physics of the simulated follower [default: the built-in configs/ur10e_sim.toml].
    #[arg(long)]
    sim_config: Option<PathBuf>,
    #[command(flatten)]
    net: crate::net_args::NetArgs,
}

pub fn run(args: &TeleopArgs) -> Result<()> {
    let tls = args.net.check(&args.listen, &args.connect)?;
    let (text, origin) = crate::builtin::read(args.config.as_deref(), &crate::builtin::TELEOP)?;
    let cfg = TeleopConfig::from_toml_str(&text, &origin)?;
    let (leader_text, leader_origin) = crate::builtin::robot(&cfg.leader)?;
    let (follower_text, follower_origin) = crate::builtin::robot(&cfg.follower)?;
    let leader_model = KinematicModel::from_urdf_str(&leader_text, &leader_origin)?;
    let mut follower_urdf =
        kinecorr_correspondence::kinematics::read_urdf(&follower_text, &follower_origin)?.0;
    if !cfg.follower.starts_with("builtin:") {
        crate::embodiment_file::resolve_meshes(
            &mut follower_urdf,
            std::path::Path::new(&cfg.follower),
            &args.package_path,
            "follower",
        )?;
    }
    let follower_model = KinematicModel::from_urdf(&follower_urdf, &follower_origin)?;
    let follower = Follower::new(
        leader_model.clone(),
        follower_model.clone(),
        &follower_urdf,
        &cfg,
    )
    .with_context(|| format!("building the follower from {origin}"))?;
    let shapes: Vec<ObstacleShape> = cfg
        .obstacle
        .iter()
        .map(|o| match o {
            Obstacle::Sphere { center, radius } => ObstacleShape::Ball(*center, *radius),
            Obstacle::Box {
                center,
                half_extents,
            } => ObstacleShape::Cuboid(*center, *half_extents),
        })
        .collect();
    let recorder = match &args.report {
        Some(_) => {
            let clearance = Clearance::new(
                &follower_model,
                &follower_urdf,
                cfg.rmp.self_collision.skip_neighbours,
                &shapes,
            )
            .map_err(|e| anyhow!("follower {}: {e}", cfg.follower))?;
            Some(Recorder::new(&follower, &cfg, clearance))
        }
        None => None,
    };
    let sim = simulated(args, &follower_model, &follower_urdf, &follower)?;
    let law = match args.follower.as_str() {
        "rmp" => Law::Rmp,
        "ik" => Law::Ik(Box::new(follower.ik_baseline())),
        other => bail!("--follower {other:?}: expected rmp or ik"),
    };
    let (scripted, duration) = leader_plan(args)?;
    let session = args
        .net
        .open("peer", &args.listen, &args.connect, tls.as_ref())?;
    let stop = crate::stop_on_signal()?;
    let leader_thread = match scripted {
        Some(motion) => {
            let traj = scripted::trajectory(
                &leader_model,
                &follower.calibration.leader_home,
                "panda_hand",
                motion,
                args.leader_rate,
            )?;
            Some(kinecorr_teleop::leader::spawn_scripted(
                &session,
                &args.name,
                traj,
                args.leader_rate,
                stop.clone(),
            )?)
        }
        None => None,
    };
    println!(
        "kinecorr: teleop {} ({}) on {}",
        args.name, args.follower, args.listen
    );
    let mut teleop = Teleop::new(follower, law, &cfg, sim, recorder);
    let outcome = kinecorr_teleop::run(&session, &args.name, &mut teleop, &stop, duration);
    stop.store(true, Ordering::SeqCst);
    if let Some(t) = leader_thread {
        let _ = t.join();
    }
    outcome?;
    eprintln!("kinecorr: teleop stopped after {}", teleop.summary());
    if let Some(path) = &args.report {
        let report = teleop
            .report(&args.follower, &args.leader)
            .expect("a recorder whenever a report is asked for");
        std::fs::write(path, serde_json::to_string(&report)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    session.close().wait().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// With `--simulate`: the follower as a rapier multibody tracking the commands with PD.
fn simulated(
    args: &TeleopArgs,
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    follower: &Follower,
) -> Result<Option<kinecorr_sim::RobotWorld>> {
    if !args.simulate {
        return Ok(None);
    }
    let (text, origin) =
        crate::builtin::read(args.sim_config.as_deref(), &crate::builtin::UR10E_SIM)?;
    let physics = kinecorr_sim::PhysicsConfig::from_toml_str(&text, &origin)?;
    let mut init = model.zero_configuration();
    init.q.copy_from_slice(&follower.q);
    let world = kinecorr_sim::RobotWorld::new(model, urdf, &physics, &init)
        .with_context(|| format!("building the simulated follower from {origin}"))?;
    Ok(Some(world))
}

/// The scripted leader's motion, if `--leader` names one, and how long to run.
fn leader_plan(args: &TeleopArgs) -> Result<(Option<Motion>, Option<f64>)> {
    let scripted = match args.leader.as_str() {
        "zenoh" => None,
        s => match s.strip_prefix("scripted:") {
            Some(m) => Some(Motion::from_name(m)?),
            None => bail!("--leader {s:?}: expected zenoh or scripted:<motion>"),
        },
    };
    if !(args.leader_rate.is_finite() && args.leader_rate > 0.0) {
        bail!(
            "--leader-rate {}: expected a finite value > 0",
            args.leader_rate
        );
    }
    let duration = match (args.duration, scripted) {
        (Some(d), _) if !(d.is_finite() && d > 0.0) => {
            bail!("--duration {d}: expected a finite value > 0")
        }
        (Some(d), _) => Some(d),
        (None, Some(m)) => Some(m.duration() + scripted::HOLD_S),
        (None, None) => None,
    };
    Ok((scripted, duration))
}
