//! `kinecorr serve`: the imitation task over Zenoh. One queryable answers every key of this
//! server (`kinecorr/<id>/**`, see `docs/protocol.md`); a liveliness token announces it.

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{Result, anyhow, bail};
use kinecorr_protocol::keys;
use zenoh::Wait;

use crate::service::{Assets, Limits, Service};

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
    /// Task configuration [default: the built-in configs/h1_imitation.toml].
    #[arg(long)]
    config: Option<PathBuf>,
    /// Reference calibration and retargeting [default: the built-in configs/retarget.toml].
    #[arg(long)]
    retarget_config: Option<PathBuf>,
    /// The robot [default: the built-in configs/robots/h1.urdf].
    #[arg(long)]
    robot: Option<PathBuf>,
    /// The reference motion (default: the downloaded default walk).
    #[arg(long)]
    motion: Option<PathBuf>,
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
    /// Turn Zenoh multicast scouting and gossip on (off by default: loopback only).
    #[arg(long)]
    scouting: bool,
    /// Allow endpoints beyond loopback (plain TCP: unencrypted, unauthenticated).
    #[arg(long)]
    insecure_network: bool,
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
    crate::zenoh_net::check_network(
        std::slice::from_ref(&args.listen),
        &args.connect,
        args.insecure_network,
    )?;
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
    let motion_path = args
        .motion
        .clone()
        .unwrap_or_else(|| crate::retarget_cmd::default_motion_dir().join("humanoid3d_walk.txt"));
    let assets = Assets::load(
        args.config.as_deref(),
        args.retarget_config.as_deref(),
        args.robot.as_deref(),
        &motion_path,
    )?;
    let limits = Limits {
        max_sessions: args.max_sessions,
        max_envs_per_session: args.max_envs,
        max_message_bytes: args.max_message_bytes,
        lease: Duration::from_secs_f64(args.lease_s),
    };
    let service = Service::new(assets, limits);

    let session = crate::zenoh_net::open("peer", &args.listen, &args.connect, args.scouting)?;
    let capacity = service.capacity();
    let service = Arc::new(Mutex::new(service));
    // Requests are handled in the queryable's callback, in arrival order, one at a time (the
    // lock), so the main thread is free to check leases on a clock, busy or idle.
    let handler = service.clone();
    let queryable = session
        .declare_queryable(keys::server(&args.id))
        .callback(move |query| {
            let bytes = query
                .payload()
                .map(|p| p.to_bytes().into_owned())
                .unwrap_or_default();
            let reply = handler
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .handle(&bytes);
            if let Err(e) = query.reply(query.key_expr().clone(), reply).wait() {
                tracing::warn!("reply failed: {e}");
            }
        })
        .wait()
        .map_err(|e| anyhow!("{e}"))?;
    // A client's liveliness token vanishes when it closes or dies: free its sessions then,
    // rather than when their lease runs out (the lease stays the fallback).
    let dropper = service.clone();
    let _clients = session
        .liveliness()
        .declare_subscriber(keys::clients(&args.id))
        .callback(move |sample| {
            if sample.kind() != zenoh::sample::SampleKind::Delete {
                return;
            }
            let client = sample.key_expr().as_str().rsplit('/').next();
            if let Some(client) = client.and_then(|c| c.parse::<u64>().ok()) {
                dropper
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .drop_client(client);
            }
        })
        .wait()
        .map_err(|e| anyhow!("{e}"))?;
    let _token = session
        .liveliness()
        .declare_token(keys::announce(&args.id, capacity))
        .wait()
        .map_err(|e| anyhow!("{e}"))?;
    let stop = crate::stop_on_signal()?;
    tracing::info!(listen = %args.listen, id = %args.id, "serving");
    // The readiness line scripts and tests wait for.
    println!("kinecorr: serving {} on {}", args.id, args.listen);
    // Leases are checked every 200 ms, busy or not.
    while !stop.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(200));
        service.lock().unwrap_or_else(|e| e.into_inner()).expire();
    }
    tracing::info!("shutting down");
    drop(queryable);
    session.close().wait().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
