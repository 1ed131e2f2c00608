//! The Zenoh configuration every `kinecorr` process uses: explicit endpoints, multicast scouting
//! and gossip off unless asked for, so nothing leaves loopback by default.

use anyhow::{Result, anyhow};

/// A Zenoh config in `mode` ("peer" or "router") listening on `listen` and connecting to
/// `connect`; `scouting` turns multicast scouting and gossip on.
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
