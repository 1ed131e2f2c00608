//! Command-line options for mutual TLS, shared by the subcommands that open Zenoh sessions.

use std::path::PathBuf;

use anyhow::{Result, bail};
use kinecorr_serve::net::Tls;

/// Mutual TLS on `tls/` endpoints: all three files or none.
#[derive(clap::Args, Debug, Default)]
pub struct TlsArgs {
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
    pub fn tls(&self) -> Result<Option<Tls>> {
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
