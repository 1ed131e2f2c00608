//! `kinecorr teleop`: a follower arm imitating a leader over Zenoh (`docs/teleop.md`). Each
//! control cycle reads the newest leader state, runs every RMP (or the IK baseline), resolves,
//! integrates and publishes the follower state; with `--leader scripted:<motion>` a built-in
//! leader publishes a Panda motion on the same key, so the whole path is exercised.

use kinecorr_config::TomlConfig;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use kinecorr_correspondence::KinematicModel;
use kinecorr_protocol::teleop::{
    FollowerState, LeaderState, MAX_LEADER_BYTES, TELEOP_VERSION, follower_key, leader_key, status,
};
use kinecorr_rmp::episode::{Meter, Trace};
use kinecorr_rmp::geometry::Obstacle;
use kinecorr_rmp::ik::DlsIk;
use kinecorr_rmp::scripted::{self, Motion};
use kinecorr_rmp::{Follower, TeleopConfig};
use kinecorr_sim::{Clearance, ObstacleShape};
use serde::Serialize;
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
    /// Turn Zenoh multicast scouting and gossip on (off by default: loopback only).
    #[arg(long)]
    scouting: bool,
    /// Allow plain TCP endpoints beyond loopback (unencrypted, unauthenticated); with TLS, use
    /// tls/ endpoints instead.
    #[arg(long)]
    insecure_network: bool,
    #[command(flatten)]
    tls: crate::tls_args::TlsArgs,
    /// A Zenoh config file (JSON5) under Kinecorr's own settings, for what has no flag here,
    /// e.g. `access_control` (which certificate may use which keys; docs/protocol.md).
    #[arg(long)]
    zenoh_config: Option<std::path::PathBuf>,
}

#[derive(Serialize)]
struct Report {
    follower: String,
    leader: String,
    rate_hz: f64,
    cycles: u64,
    /// Whole cycle: read the leader, every RMP, resolve, integrate, publish.
    cycle_us_median: f64,
    cycle_us_p99: f64,
    cycle_us_max: f64,
    /// Cycles that overran the period.
    overruns: u64,
    leader_messages: u64,
    bad_leader_messages: u64,
    stale_cycles: u64,
    rmp_nodes: usize,
    tracking: kinecorr_rmp::episode::Summary,
    /// Smallest distances measured with the URDF's collision shapes (not the RMPs' spheres),
    /// m, negative inside: to the obstacles, between links more than `skip_neighbours` apart.
    urdf_obstacle_distance_min: f64,
    urdf_self_distance_min: f64,
    trace: Trace,
    /// The same per cycle.
    urdf_obstacle_distance: Vec<f64>,
    urdf_self_distance: Vec<f64>,
    /// Both arms' graph nodes at 25 Hz, for pictures (`scripts/draw_teleop.py`).
    frames: Frames,
    /// With `--simulate`: the largest joint error of the simulated arm against the commands
    /// per cycle (rad), and its maximum and mean over the run.
    sim_tracking_error: Vec<f64>,
    sim_tracking_error_max: Option<f64>,
    sim_tracking_error_mean: Option<f64>,
}

/// Node positions of both arms over time (the leader's placed in the follower's world).
#[derive(Serialize, Default)]
struct Frames {
    rate_hz: f64,
    leader_edges: Vec<[usize; 2]>,
    follower_edges: Vec<[usize; 2]>,
    /// X*: (leader node, follower node).
    pairs: Vec<(usize, usize)>,
    leader: Vec<Vec<[f64; 3]>>,
    follower: Vec<Vec<[f64; 3]>>,
    /// The home anchor added to each leader node (subtract it to draw the leader's own shape).
    leader_anchor: Vec<[f64; 3]>,
    obstacles: Vec<Obstacle>,
}

enum Law {
    Rmp,
    Ik(Box<DlsIk>),
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

pub fn run(args: &TeleopArgs) -> Result<()> {
    let tls = args.tls.tls()?;
    kinecorr_serve::net::check_network(
        std::slice::from_ref(&args.listen),
        &args.connect,
        args.insecure_network,
        tls.as_ref(),
    )?;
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
    let mut follower = Follower::new(
        leader_model.clone(),
        follower_model.clone(),
        &follower_urdf,
        &cfg,
    )
    .with_context(|| format!("building the follower from {origin}"))?;
    let mut meter = Meter::new(
        &follower,
        &cfg.obstacle,
        cfg.rmp.self_collision.skip_neighbours,
    );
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
    let clearance = Clearance::new(
        &follower_model,
        &follower_urdf,
        cfg.rmp.self_collision.skip_neighbours,
        &shapes,
    )
    .map_err(|e| anyhow::anyhow!("follower {}: {e}", cfg.follower))?;
    let (mut urdf_obstacle, mut urdf_self) = (Vec::new(), Vec::new());
    let mut sim = if args.simulate {
        let (text, origin) =
            crate::builtin::read(args.sim_config.as_deref(), &crate::builtin::UR10E_SIM)?;
        let physics = kinecorr_sim::PhysicsConfig::from_toml_str(&text, &origin)?;
        let mut init = follower_model.zero_configuration();
        init.q.copy_from_slice(&follower.q);
        let world = kinecorr_sim::RobotWorld::new(&follower_model, &follower_urdf, &physics, &init)
            .with_context(|| format!("building the simulated follower from {origin}"))?;
        Some(world)
    } else {
        None
    };
    let mut sim_error = Vec::new();
    let mut frames = Frames {
        rate_hz: 25.0,
        leader_edges: follower.calibration.leader.topology().edges.clone(),
        follower_edges: follower.calibration.follower.topology().edges.clone(),
        pairs: follower.calibration.correspondence().pairs.clone(),
        obstacles: cfg.obstacle.clone(),
        leader_anchor: follower
            .calibration
            .anchor
            .iter()
            .map(|a| [a.x, a.y, a.z])
            .collect(),
        ..Frames::default()
    };
    let frame_every = ((cfg.control.rate_hz / frames.rate_hz).round() as u64).max(1);
    let mut law = match args.follower.as_str() {
        "rmp" => Law::Rmp,
        "ik" => Law::Ik(Box::new(follower.ik_baseline())),
        other => bail!("--follower {other:?}: expected rmp or ik"),
    };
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
    let session = kinecorr_serve::net::open(
        "peer",
        &args.listen,
        &args.connect,
        args.scouting,
        tls.as_ref(),
        args.zenoh_config.as_deref(),
    )?;
    let subscriber = session
        .declare_subscriber(leader_key(&args.name))
        .wait()
        .map_err(|e| anyhow!("{e}"))?;
    let publisher = session
        .declare_publisher(follower_key(&args.name))
        .wait()
        .map_err(|e| anyhow!("{e}"))?;
    let stop = crate::stop_on_signal()?;
    // The scripted leader: its own thread and publisher, at its own rate.
    let leader_thread = match scripted {
        Some(motion) => {
            let traj = scripted::trajectory(
                &leader_model,
                &follower.calibration.leader_home,
                "panda_hand",
                motion,
                args.leader_rate,
            )?;
            let publisher = session
                .declare_publisher(leader_key(&args.name))
                .wait()
                .map_err(|e| anyhow!("{e}"))?;
            let stop = stop.clone();
            let period = Duration::from_secs_f64(1.0 / args.leader_rate);
            Some(std::thread::spawn(move || {
                let start = Instant::now();
                for (k, q) in traj.iter().enumerate() {
                    if stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let msg = LeaderState {
                        version: TELEOP_VERSION,
                        seq: k as u64 + 1,
                        q: q.clone(),
                    };
                    let _ = publisher.put(kinecorr_protocol::encode(&msg)).wait();
                    let next = start + period * (k as u32 + 1);
                    if let Some(wait) = next.checked_duration_since(Instant::now()) {
                        std::thread::sleep(wait);
                    }
                }
            }))
        }
        None => None,
    };
    let period = Duration::from_secs_f64(1.0 / cfg.control.rate_hz);
    let stale_after = Duration::from_secs_f64(cfg.control.stale_after_s);
    println!(
        "kinecorr: teleop {} ({}) on {}",
        args.name, args.follower, args.listen
    );
    let start = Instant::now();
    let (mut last_valid, mut leader_seq, mut state) = (None::<Instant>, 0u64, status::WAITING);
    let mut message = String::new();
    let (mut received, mut bad, mut stale_cycles, mut overruns) = (0u64, 0u64, 0u64, 0u64);
    let mut cycle_us = Vec::new();
    let mut trace = Trace::default();
    let mut cycle = 0u64;
    while !stop.load(Ordering::SeqCst) && duration.is_none_or(|d| start.elapsed().as_secs_f64() < d)
    {
        let t0 = Instant::now();
        // The newest leader state; every message is checked, the last valid one is used.
        let mut newest = None;
        while let Ok(Some(sample)) = subscriber.try_recv() {
            received += 1;
            let bytes = sample.payload().to_bytes();
            let checked =
                kinecorr_protocol::decode_bounded::<LeaderState>(&bytes, MAX_LEADER_BYTES)
                    .map_err(|e| format!("malformed leader message: {e}"))
                    .and_then(|m| {
                        if m.version != TELEOP_VERSION {
                            return Err(format!(
                                "leader message version {}: expected {TELEOP_VERSION}",
                                m.version
                            ));
                        }
                        follower.check_leader(&m.q).map_err(|e| e.to_string())?;
                        Ok(m)
                    });
            match checked {
                Ok(m) => newest = Some(m),
                Err(e) => {
                    bad += 1;
                    message = e;
                    state = status::BAD_LEADER;
                }
            }
        }
        if let Some(m) = newest {
            follower.set_leader(Some(&m.q))?;
            leader_seq = m.seq;
            last_valid = Some(t0);
            state = status::FOLLOWING;
            message.clear();
        } else if state == status::FOLLOWING && last_valid.is_some_and(|t| t0 - t > stale_after) {
            state = status::STALE;
        }
        if state != status::FOLLOWING {
            follower.set_leader(None)?;
            stale_cycles += u64::from(state == status::STALE);
        }
        let d_c = match &mut law {
            Law::Rmp => follower.step().d_c,
            Law::Ik(ik) => follower.step_ik(ik).d_c,
        };
        cycle += 1;
        let out = FollowerState {
            cycle,
            leader_seq,
            status: state,
            q: follower.q.clone(),
            qd: follower.qd.clone(),
            d_c,
            message: message.clone(),
        };
        publisher
            .put(kinecorr_protocol::encode(&out))
            .wait()
            .map_err(|e| anyhow!("{e}"))?;
        let elapsed = t0.elapsed();
        cycle_us.push(elapsed.as_secs_f64() * 1e6);
        // The plant, outside the timed cycle: the simulated arm tracks the commands.
        if let Some(world) = sim.as_mut() {
            world.set_targets(&follower.q);
            world.step();
            let q = world.state().config.q;
            sim_error.push(
                q.iter()
                    .zip(&follower.q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        if elapsed > period {
            overruns += 1;
        }
        if args.report.is_some() {
            trace.d_c.push(d_c);
            let (q, qd, expert) = (
                follower.q.clone(),
                follower.qd.clone(),
                follower.expert_poses().to_vec(),
            );
            meter.record(&mut trace, &q, &qd, &expert);
            let (o, own) = clearance.distances(follower.link_poses());
            urdf_obstacle.push(o);
            urdf_self.push(own);
            if cycle % frame_every == 1 || frame_every == 1 {
                let xyz = |p: &nalgebra::Isometry3<f64>| {
                    let v = p.translation.vector;
                    [v.x, v.y, v.z]
                };
                frames
                    .leader
                    .push(follower.expert_poses().iter().map(xyz).collect());
                let node_links = follower.calibration.follower.node_links().to_vec();
                let poses = follower.link_poses();
                frames
                    .follower
                    .push(node_links.iter().map(|&l| xyz(&poses[l])).collect());
            }
        }
        let next = start + period * (cycle as u32);
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    stop.store(true, Ordering::SeqCst);
    if let Some(t) = leader_thread {
        let _ = t.join();
    }
    let mut sorted = cycle_us.clone();
    sorted.sort_by(f64::total_cmp);
    eprintln!(
        "kinecorr: teleop stopped after {cycle} cycles: cycle median {:.1} us, p99 {:.1} us, {overruns} overruns; {received} leader messages ({bad} refused)",
        percentile(&sorted, 0.5),
        percentile(&sorted, 0.99)
    );
    if let Some(path) = &args.report {
        let report = Report {
            follower: args.follower.clone(),
            leader: args.leader.clone(),
            rate_hz: cfg.control.rate_hz,
            cycles: cycle,
            cycle_us_median: percentile(&sorted, 0.5),
            cycle_us_p99: percentile(&sorted, 0.99),
            cycle_us_max: sorted.last().copied().unwrap_or(0.0),
            overruns,
            leader_messages: received,
            bad_leader_messages: bad,
            stale_cycles,
            rmp_nodes: follower.flow().nodes().len(),
            tracking: trace.summary(),
            urdf_obstacle_distance_min: urdf_obstacle.iter().copied().fold(f64::INFINITY, f64::min),
            urdf_self_distance_min: urdf_self.iter().copied().fold(f64::INFINITY, f64::min),
            trace,
            urdf_obstacle_distance: urdf_obstacle,
            urdf_self_distance: urdf_self,
            frames,
            sim_tracking_error_max: (!sim_error.is_empty())
                .then(|| sim_error.iter().copied().fold(0.0, f64::max)),
            sim_tracking_error_mean: (!sim_error.is_empty())
                .then(|| sim_error.iter().sum::<f64>() / sim_error.len() as f64),
            sim_tracking_error: sim_error,
        };
        std::fs::write(path, serde_json::to_string(&report)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    drop(subscriber);
    session.close().wait().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
