//! `kinecorr serve`: the imitation task over Zenoh, a thin main over `kinecorr_serve` (arguments,
//! the built-in or given files, the signal that stops it).

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Result, anyhow, bail};
use kinecorr_config::TomlConfig;
use kinecorr_motion::RetargetingConfig;
use kinecorr_serve::{Assets, Limits, Service};
use zenoh::Wait;

use crate::builtin;
use crate::embodiment_file;

/// What a task is built from: the task and retargeting files, the robot and its packages, the
/// clips (`serve` and `contract` read the same).
#[derive(clap::Args, Debug)]
pub struct TaskFiles {
    /// Task configuration [default: the built-in configs/h1_imitation.toml].
    #[arg(long)]
    config: Option<PathBuf>,
    /// Reference calibration and retargeting [default: the built-in configs/retarget.toml].
    #[arg(long)]
    retarget_config: Option<PathBuf>,
    /// The robot [default: the built-in configs/robots/h1.urdf].
    #[arg(long)]
    robot: Option<PathBuf>,
    /// A folder holding the packages that the robot's `package://` mesh names point into
    /// (repeatable; before ROS_PACKAGE_PATH and the URDF's own folders).
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Clips: a BVH or DeepMimic file, or a folder of them (repeatable). The first clip is the
    /// default one and calibrates the rest, which need its skeleton; a clip is named by its file
    /// stem [default: the downloaded default walk, then the other DeepMimic clips beside it].
    #[arg(long)]
    motion: Vec<PathBuf>,
}

impl TaskFiles {
    /// The assets sessions are built from (`load_assets`), the default walk fetched if needed.
    pub fn assets(&self) -> Result<Assets> {
        let motions = if self.motion.is_empty() {
            let dir = crate::fetch_cmd::default_motion_dir_fetched()?;
            vec![dir.join("humanoid3d_walk.txt"), dir]
        } else {
            self.motion.clone()
        };
        load_assets(
            self.config.as_deref(),
            self.retarget_config.as_deref(),
            self.robot.as_deref(),
            &self.package_path,
            &motions,
        )
    }
}

/// Arguments of `kinecorr serve`.
#[derive(clap::Args, Debug)]
pub struct ServeArgs {
    /// Zenoh endpoint to listen on (loopback unless you say otherwise).
    #[arg(long, default_value = "tcp/127.0.0.1:7447")]
    listen: String,
    /// Zenoh endpoints to connect to as well, e.g. a `kinecorr router` (repeatable).
    #[arg(long)]
    connect: Vec<String>,
    /// Server id: its keys are kinecorr/<id>/... (distinct per server behind one router).
    #[arg(long, default_value = "kinecorr")]
    id: String,
    #[command(flatten)]
    files: TaskFiles,
    /// Sessions open at once.
    #[arg(long, default_value_t = 8)]
    max_sessions: usize,
    /// Envs per session.
    #[arg(long, default_value_t = 1024)]
    max_envs: usize,
    /// Largest request, bytes.
    #[arg(long, default_value_t = kinecorr_protocol::DEFAULT_MAX_MESSAGE_BYTES)]
    max_message_bytes: usize,
    /// Seconds without requests after which a session is freed.
    #[arg(long, default_value_t = 30.0)]
    lease_s: f64,
    #[command(flatten)]
    net: crate::net_args::NetArgs,
}

pub fn run(args: &ServeArgs) -> Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info,zenoh=warn".into()),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let tls = args.net.check(&args.listen, &args.connect)?;
    if !(args.lease_s.is_finite() && args.lease_s > 0.0) {
        bail!("--lease-s {}: expected a finite value > 0", args.lease_s);
    }
    if args.id.is_empty()
        || !args
            .id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        bail!(
            "--id {:?}: expected letters, digits, '-' or '_' (it is one chunk of Zenoh keys)",
            args.id
        );
    }
    if args.max_sessions == 0 || args.max_envs == 0 {
        bail!("--max-sessions and --max-envs must be at least 1");
    }
    let assets = args.files.assets()?;
    let limits = Limits {
        max_sessions: args.max_sessions,
        max_envs_per_session: args.max_envs,
        max_message_bytes: args.max_message_bytes,
        lease: Duration::from_secs_f64(args.lease_s),
    };
    let service = Service::new(assets, limits);
    let session = args
        .net
        .open("peer", &args.listen, &args.connect, tls.as_ref())?;
    let stop = crate::stop_on_signal()?;
    kinecorr_serve::server::run(&session, &args.id, service, &stop, || {
        tracing::info!(listen = %args.listen, id = %args.id, "serving");
        // The readiness line scripts and tests wait for.
        println!("kinecorr: serving {} on {}", args.id, args.listen);
    })?;
    session.close().wait().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// The task config, retargeting settings and robot (each the built-in file when no path is
/// given; for a robot other than H1, what its URDF gives derived where no config names it; a
/// robot file's collision meshes resolved against its folder and `package_path`) and the clips.
pub fn load_assets(
    config: Option<&Path>,
    retarget_config: Option<&Path>,
    robot: Option<&Path>,
    package_path: &[PathBuf],
    motions: &[PathBuf],
) -> Result<Assets> {
    let configs = crate::robot_cmd::configs(config, retarget_config, robot, package_path, true)?;
    if let Some(d) = &configs.derived {
        tracing::info!(
            pelvis_height = d.base_height,
            knees = %format!("{} {}", d.legs[0].knee, d.legs[1].knee),
            "robot: what no config names derived from its URDF (kinecorr robot inspect)"
        );
    }
    let (task, retarget) = (configs.task, configs.retarget);
    let bvh = RetargetingConfig::from_toml_str(&retarget.0, &retarget.1)?.bvh;
    let clips = embodiment_file::read_clips(motions, None, &bvh)?;
    let robot_file = robot;
    let robot = builtin::read(robot, &builtin::H1)?;
    let mut assets = Assets::new(
        (&task.0, &task.1),
        (&retarget.0, &retarget.1),
        (&robot.0, &robot.1),
        clips,
    )?;
    if let Some(file) = robot_file {
        embodiment_file::resolve_meshes(&mut assets.urdf, file, package_path, "robot")?;
    }
    Ok(assets)
}
