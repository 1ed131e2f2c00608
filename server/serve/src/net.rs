//! The Zenoh configuration every `kinecorr` process uses: explicit endpoints, multicast scouting
//! and gossip off unless asked for, so nothing leaves loopback by default; beyond loopback, mutual
//! TLS (`tls/` endpoints, certificates from files) or an explicit insecure flag.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Mutual TLS: this process's certificate and private key (PEM), and the CA certificate that
/// must have signed every peer's. A listener refuses a peer without a certificate from that CA;
/// a connector refuses a listener whose certificate is not from it or not for the host it
/// dialled (its name or IP address must be in the certificate).
#[derive(Clone, Debug, PartialEq)]
pub struct Tls {
    /// The CA certificate (PEM) that signs every peer's certificate.
    pub ca: PathBuf,
    /// This process's certificate (PEM), signed by the CA.
    pub cert: PathBuf,
    /// This process's private key (PEM).
    pub key: PathBuf,
}

impl Tls {
    /// The files, checked to exist (the error names the missing one and its flag).
    pub fn new(ca: PathBuf, cert: PathBuf, key: PathBuf) -> Result<Self> {
        for (flag, path) in [
            ("--tls-ca", &ca),
            ("--tls-cert", &cert),
            ("--tls-key", &key),
        ] {
            if !path.is_file() {
                return Err(Error::Network(format!(
                    "{flag} {}: no such file",
                    path.display()
                )));
            }
        }
        Ok(Self { ca, cert, key })
    }
}

/// Zenoh's runtimes on two threads, in the syntax of Zenoh's `ZENOH_RUNTIME` variable: one
/// receives and routes (network receive, application, acceptor), one transmits. A request crosses
/// Zenoh's threads several times per round trip and each hand-off is a wake-up, tens of
/// microseconds on a virtual machine; with Zenoh's defaults (two receive workers and three more
/// runtimes) the bare loopback round trip is about 1.5x this one's (`docs/benchmarks.md`). The
/// transmitter keeps a thread of its own: a reply bigger than Zenoh's send queue is pushed from
/// the receiving thread (the queryable's callback) and would wait for itself on one thread. A
/// server gives Zenoh nothing more to do in parallel: its requests are served one at a time (the
/// service's lock) and the physics runs on rayon's threads. A router only forwards: through one,
/// the bare round trip is about 0.7x of the default runtime's.
pub const LOW_LATENCY_RUNTIME: &str = "(rx: (worker_threads: 1), app: (handover: rx), \
     net: (handover: rx), acc: (handover: rx))";

/// Puts this process's Zenoh on [`LOW_LATENCY_RUNTIME`] unless `ZENOH_RUNTIME` is already set
/// (a user's own setting wins). Zenoh reads the variable once, when it first starts a runtime;
/// call this first thing in `main`, before any thread exists.
#[allow(unsafe_code)]
pub fn use_low_latency_runtime() {
    if std::env::var_os("ZENOH_RUNTIME").is_none() {
        // SAFETY: called at the start of `main`, before any other thread exists, so nothing
        // reads the environment while it changes (the documented condition of `set_var`).
        unsafe { std::env::set_var("ZENOH_RUNTIME", LOW_LATENCY_RUNTIME) };
    }
}

/// Whether a Zenoh endpoint (`tcp/127.0.0.1:7447`, `tcp/[::1]:7447`, `tcp/localhost:7447`, a
/// unix socket) stays on this machine.
pub fn is_loopback(endpoint: &str) -> bool {
    let endpoint = endpoint.split(['#', '?']).next().unwrap_or("");
    let Some((proto, address)) = endpoint.split_once('/') else {
        return false;
    };
    if proto.starts_with("unixsock") {
        return true;
    }
    let host = address.rsplit_once(':').map_or(address, |(h, _)| h);
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// Refuses endpoints that leave this machine unless they are `tls/` ones with `tls` configured
/// (mutual TLS) or `insecure_network` is given (plain TCP: unencrypted, unauthenticated); a
/// `tls/` endpoint needs `tls`.
pub fn check_network(
    listen: &[String],
    connect: &[String],
    insecure_network: bool,
    tls: Option<&Tls>,
) -> Result<()> {
    let all = || listen.iter().chain(connect);
    if tls.is_none()
        && let Some(e) = all().find(|e| e.starts_with("tls/"))
    {
        return Err(Error::Network(format!(
            "{e} is a TLS endpoint: give --tls-ca, --tls-cert and --tls-key"
        )));
    }
    if insecure_network {
        return Ok(());
    }
    let covered = |e: &&String| is_loopback(e) || (tls.is_some() && e.starts_with("tls/"));
    if let Some(e) = all().find(|e| !covered(e)) {
        return Err(Error::Network(format!(
            "{e} is not a loopback endpoint: beyond loopback use a tls/ endpoint with --tls-ca, \
             --tls-cert and --tls-key (mutual TLS), or pass --insecure-network to send plain TCP \
             (unencrypted, unauthenticated) on a network you trust"
        )));
    }
    Ok(())
}

/// A Zenoh config in `mode` ("peer" or "router") listening on `listen` and connecting to
/// `connect`; `scouting` turns multicast scouting and gossip on; `tls` sets up mutual TLS for
/// `tls/` endpoints (both directions: a server listens and connects to a router). `base` is a
/// user's Zenoh config file (JSON5) these settings go over, for what Kinecorr has no flag for:
/// access control (`access_control`: which certificate may use which keys), buffers, timeouts.
/// Call [`check_network`] first.
pub fn config(
    mode: &str,
    listen: &[String],
    connect: &[String],
    scouting: bool,
    tls: Option<&Tls>,
    base: Option<&Path>,
) -> Result<zenoh::Config> {
    let mut c = match base {
        Some(path) => zenoh::Config::from_file(path)
            .map_err(|e| Error::Network(format!("--zenoh-config {}: {e}", path.display())))?,
        None => zenoh::Config::default(),
    };
    let list = |v: &[String]| {
        format!(
            "[{}]",
            v.iter()
                .map(|e| format!("\"{e}\""))
                .collect::<Vec<_>>()
                .join(",")
        )
    };
    let on = if scouting { "true" } else { "false" };
    let mut keys = vec![
        ("mode", format!("\"{mode}\"")),
        ("listen/endpoints", list(listen)),
        ("connect/endpoints", list(connect)),
        ("scouting/multicast/enabled", on.to_string()),
        ("scouting/gossip/enabled", on.to_string()),
    ];
    if let Some(t) = tls {
        let path =
            |p: &PathBuf| serde_json::to_string(&p.display().to_string()).unwrap_or_default();
        keys.extend([
            ("transport/link/tls/root_ca_certificate", path(&t.ca)),
            ("transport/link/tls/listen_certificate", path(&t.cert)),
            ("transport/link/tls/listen_private_key", path(&t.key)),
            ("transport/link/tls/connect_certificate", path(&t.cert)),
            ("transport/link/tls/connect_private_key", path(&t.key)),
            ("transport/link/tls/enable_mtls", "true".into()),
            ("transport/link/tls/verify_name_on_connect", "true".into()),
        ]);
    }
    for (key, value) in keys {
        c.insert_json5(key, &value)
            .map_err(|e| Error::Network(format!("zenoh config {key} = {value}: {e}")))?;
    }
    Ok(c)
}

/// Opens a Zenoh session in `mode` on `listen` (see [`config`]); the error names the endpoint.
pub fn open(
    mode: &str,
    listen: &str,
    connect: &[String],
    scouting: bool,
    tls: Option<&Tls>,
    base: Option<&Path>,
) -> Result<zenoh::Session> {
    use zenoh::Wait;
    let config = config(mode, &[listen.to_owned()], connect, scouting, tls, base)?;
    zenoh::open(config)
        .wait()
        .map_err(|e| Error::zenoh(format!("opening a Zenoh {mode} on {listen}"), e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_endpoints_pass_and_others_need_the_flag() {
        for e in [
            "tcp/127.0.0.1:7447",
            "tcp/[::1]:7447",
            "tcp/localhost:7447",
            "tcp/127.0.0.2:1#x=y",
            "unixsock-stream//tmp/s",
        ] {
            assert!(is_loopback(e), "{e}");
        }
        for e in [
            "tcp/0.0.0.0:7447",
            "tcp/192.168.1.4:7447",
            "tcp/[::]:7447",
            "tcp/example.com:7447",
            "garbage",
        ] {
            assert!(!is_loopback(e), "{e}");
        }
        let err = check_network(&["tcp/0.0.0.0:7447".into()], &[], false, None)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("tcp/0.0.0.0:7447") && err.contains("--insecure-network"),
            "{err}"
        );
        assert!(check_network(&["tcp/0.0.0.0:7447".into()], &[], true, None).is_ok());
        assert!(
            check_network(
                &["tcp/127.0.0.1:1".into()],
                &["tcp/10.0.0.1:2".into()],
                false,
                None
            )
            .is_err()
        );
        // Beyond loopback with mutual TLS: tls/ endpoints pass, plain TCP does not.
        let files = std::env::temp_dir().join("kinecorr-net-test");
        std::fs::create_dir_all(&files).unwrap();
        for f in ["ca.pem", "c.pem", "k.pem"] {
            std::fs::write(files.join(f), "").unwrap();
        }
        let tls = Tls::new(
            files.join("ca.pem"),
            files.join("c.pem"),
            files.join("k.pem"),
        )
        .unwrap();
        assert!(check_network(&["tls/0.0.0.0:7447".into()], &[], false, Some(&tls)).is_ok());
        let err = check_network(&["tcp/0.0.0.0:7447".into()], &[], false, Some(&tls))
            .unwrap_err()
            .to_string();
        assert!(err.contains("tls/ endpoint"), "{err}");
        let err = check_network(&["tls/127.0.0.1:7447".into()], &[], false, None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("--tls-ca"), "{err}");
        let err = Tls::new(
            files.join("none.pem"),
            files.join("c.pem"),
            files.join("k.pem"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("--tls-ca") && err.contains("none.pem"),
            "{err}"
        );
    }
}
