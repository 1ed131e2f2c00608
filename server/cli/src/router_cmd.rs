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
    #[command(flatten)]
    net: crate::net_args::NetArgs,
}

pub fn run(args: &RouterArgs) -> Result<()> {
    let tls = args.net.check(&args.listen, &[])?;
    let session = args.net.open("router", &args.listen, &[], tls.as_ref())?;
    let stop = crate::stop_on_signal()?;
    println!("kinecorr: routing on {}", args.listen);
    while !stop.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(100));
    }
    session.close().wait().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}
