//! The Zenoh configuration every `kinecorr` process uses: explicit endpoints, multicast scouting
//! and gossip off unless asked for, so nothing leaves loopback by default.

use anyhow::{Result, anyhow};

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

/// Refuses endpoints that leave this machine unless `insecure_network`: the transport built in
/// is plain TCP (no TLS), so anything beyond loopback would travel unencrypted and
/// unauthenticated.
pub fn check_network(listen: &[String], connect: &[String], insecure_network: bool) -> Result<()> {
    if insecure_network {
        return Ok(());
    }
    if let Some(e) = listen.iter().chain(connect).find(|e| !is_loopback(e)) {
        return Err(anyhow!(
            "{e} is not a loopback endpoint: this build's Zenoh transport is plain TCP (no TLS), so \
             traffic there would be unencrypted and unauthenticated; pass --insecure-network to use \
             it anyway (on a network you trust), or stay on 127.0.0.1"
        ));
    }
    Ok(())
}

/// A Zenoh config in `mode` ("peer" or "router") listening on `listen` and connecting to
/// `connect`; `scouting` turns multicast scouting and gossip on. Call [`check_network`] first.
pub fn config(
    mode: &str,
    listen: &[String],
    connect: &[String],
    scouting: bool,
) -> Result<zenoh::Config> {
    let mut c = zenoh::Config::default();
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
    for (key, value) in [
        ("mode", format!("\"{mode}\"")),
        ("listen/endpoints", list(listen)),
        ("connect/endpoints", list(connect)),
        ("scouting/multicast/enabled", on.to_string()),
        ("scouting/gossip/enabled", on.to_string()),
    ] {
        c.insert_json5(key, &value)
            .map_err(|e| anyhow!("zenoh config {key} = {value}: {e}"))?;
    }
    Ok(c)
}

/// Opens a Zenoh session in `mode` on `listen` (see [`config`]); the error names the endpoint.
pub fn open(
    mode: &str,
    listen: &str,
    connect: &[String],
    scouting: bool,
) -> Result<zenoh::Session> {
    use zenoh::Wait;
    let config = config(mode, &[listen.to_owned()], connect, scouting)?;
    zenoh::open(config)
        .wait()
        .map_err(|e| anyhow!("opening a Zenoh {mode} on {listen}: {e}"))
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
        let err = check_network(&["tcp/0.0.0.0:7447".into()], &[], false)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("tcp/0.0.0.0:7447") && err.contains("--insecure-network"),
            "{err}"
        );
        assert!(check_network(&["tcp/0.0.0.0:7447".into()], &[], true).is_ok());
        assert!(
            check_network(
                &["tcp/127.0.0.1:1".into()],
                &["tcp/10.0.0.1:2".into()],
                false
            )
            .is_err()
        );
    }
}
