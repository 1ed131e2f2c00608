//! `kinecorr router`: a Zenoh router for distributed rollouts. Servers connect to it
//! (`kinecorr serve --connect`), a trainer connects to it alone, finds the servers through their
//! announcements and opens sessions on each by id (docs/protocol.md, "Many servers").

use std::sync::atomic::Ordering;
use std::time::Duration;

use anyhow::{Result, anyhow};
use zenoh::Wait;

/// Arguments of `kinecorr router`.
#[derive(clap::Args, Debug)]
pub struct RouterArgs {
    /// Zenoh endpoint to listen on (loopback unless you say otherwise).
    #[arg(long, default_value = "tcp/127.0.0.1:7447")]
    listen: String,
    /// Turn Zenoh multicast scouting and gossip on (off by default).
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

pub fn run(args: &RouterArgs) -> Result<()> {
    let tls = args.tls.tls()?;
    kinecorr_serve::net::check_network(
        std::slice::from_ref(&args.listen),
        &[],
        args.insecure_network,
        tls.as_ref(),
    )?;
    let session = kinecorr_serve::net::open(
        "router",
        &args.listen,
        &[],
        args.scouting,
        tls.as_ref(),
        args.zenoh_config.as_deref(),
    )?;
    let stop = crate::stop_on_signal()?;
    println!("kinecorr: routing on {}", args.listen);
    while !stop.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(100));
    }
    session.close().wait().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
