//! Command-line options for the Zenoh network, shared by every subcommand that opens a session
//! (`serve`, `router`, `teleop`): scouting, the loopback policy, mutual TLS, a Zenoh config file.
//! Each command keeps its own `--listen` (their defaults differ) and `--connect`.

use std::path::PathBuf;

use anyhow::{Result, bail};
use kinecorr_serve::net::Tls;

/// The network flags of a command.
#[derive(clap::Args, Debug)]
pub struct NetArgs {
    /// Turn Zenoh multicast scouting and gossip on (off by default: loopback only).
    #[arg(long)]
    scouting: bool,
    /// Allow plain TCP endpoints beyond loopback (unencrypted, unauthenticated); with TLS, use
    /// tls/ endpoints instead.
    #[arg(long)]
    insecure_network: bool,
    #[command(flatten)]
    tls: TlsArgs,
    /// A Zenoh config file (JSON5) under Kinecorr's own settings, for what has no flag here,
    /// e.g. `access_control` (which certificate may use which keys; docs/protocol.md).
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
}

impl NetArgs {
    /// Checks `listen` and `connect` against the flags (loopback unless allowed, TLS files for
    /// tls/ endpoints) before anything else is loaded; the TLS files, if any.
    pub fn check(&self, listen: &str, connect: &[String]) -> Result<Option<Tls>> {
        let tls = self.tls.tls()?;
        kinecorr_serve::net::check_network(
            std::slice::from_ref(&listen.to_owned()),
            connect,
            self.insecure_network,
            tls.as_ref(),
        )?;
        Ok(tls)
    }

    /// Opens a Zenoh session in `mode` ("peer" or "router") with the checked `tls`.
    pub fn open(
        &self,
        mode: &str,
        listen: &str,
        connect: &[String],
        tls: Option<&Tls>,
    ) -> Result<zenoh::Session> {
        kinecorr_serve::net::open(
            mode,
            listen,
            connect,
            self.scouting,
            tls,
            self.zenoh_config.as_deref(),
        )
        .map_err(Into::into)
    }
}

/// Mutual TLS on `tls/` endpoints: all three files or none.
#[derive(clap::Args, Debug, Default)]
struct TlsArgs {
    /// CA certificate (PEM) that must have signed every peer's certificate (mutual TLS on tls/
    /// endpoints, with --tls-cert and --tls-key).
    #[arg(long)]
    tls_ca: Option<PathBuf>,
    /// This process's certificate (PEM), signed by the CA; its names or IP addresses must cover
    /// the host peers dial.
    #[arg(long)]
    tls_cert: Option<PathBuf>,
    /// This process's private key (PEM).
    #[arg(long)]
    tls_key: Option<PathBuf>,
}

impl TlsArgs {
    /// The TLS files given, checked, or None.
    fn tls(&self) -> Result<Option<Tls>> {
        match (&self.tls_ca, &self.tls_cert, &self.tls_key) {
            (None, None, None) => Ok(None),
            (Some(ca), Some(cert), Some(key)) => {
                Ok(Some(Tls::new(ca.clone(), cert.clone(), key.clone())?))
            }
            _ => bail!(
                "--tls-ca, --tls-cert and --tls-key go together: give all three for mutual TLS"
            ),
        }
    }
}
