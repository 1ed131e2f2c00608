//! The leader's side: each message checked before it is used, and the built-in scripted leader
//! that publishes a Panda motion on the leader key (so the whole path is exercised).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use kinecorr_protocol::teleop::{LeaderState, MAX_LEADER_BYTES, TELEOP_VERSION, leader_key};
use kinecorr_rmp::Follower;
use zenoh::Wait;

/// A leader message decoded and checked against the follower's leader (size, version, finite
/// joint values within its limits), or what is wrong with it.
pub fn check(bytes: &[u8], follower: &Follower) -> Result<LeaderState, String> {
    let m = kinecorr_protocol::decode_bounded::<LeaderState>(bytes, MAX_LEADER_BYTES)
        .map_err(|e| format!("malformed leader message: {e}"))?;
    if m.version != TELEOP_VERSION {
        return Err(format!(
            "leader message version {}: expected {TELEOP_VERSION}",
            m.version
        ));
    }
    follower.check_leader(&m.q).map_err(|e| e.to_string())?;
    Ok(m)
}

/// Publishes `trajectory` (leader joint values) on teleoperation `name`'s leader key at `rate`
/// Hz from a thread of its own, until it ends or `stop` is set.
pub fn spawn_scripted(
    session: &zenoh::Session,
    name: &str,
    trajectory: Vec<Vec<f64>>,
    rate: f64,
    stop: Arc<AtomicBool>,
) -> crate::Result<std::thread::JoinHandle<()>> {
    let publisher = session.declare_publisher(leader_key(name)).wait()?;
    let period = Duration::from_secs_f64(1.0 / rate);
    Ok(std::thread::spawn(move || {
        let start = Instant::now();
        for (k, q) in trajectory.into_iter().enumerate() {
            if stop.load(Ordering::SeqCst) {
                break;
            }
            let msg = LeaderState {
                version: TELEOP_VERSION,
                seq: k as u64 + 1,
                q,
            };
            let _ = publisher.put(kinecorr_protocol::encode(&msg)).wait();
            let next = start + period * (k as u32 + 1);
            if let Some(wait) = next.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
    }))
}
