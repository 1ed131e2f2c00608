//! Teleoperation messages (`kinecorr teleop`, `docs/teleop.md`): the leader publishes its joint
//! state, the follower publishes its own every control cycle. Plain publications (no queries):
//! the follower always uses the newest leader state it has.

use serde::{Deserialize, Serialize};

/// Carried by every leader message; another version is refused (reported in the follower state).
pub const TELEOP_VERSION: u32 = 1;

/// Largest leader message the follower decodes, bytes.
pub const MAX_LEADER_BYTES: usize = 64 << 10;

/// The leader's joint state of teleoperation `name`.
pub fn leader_key(name: &str) -> String {
    format!("kinecorr/teleop/{name}/leader")
}

/// The follower's state of teleoperation `name`.
pub fn follower_key(name: &str) -> String {
    format!("kinecorr/teleop/{name}/follower")
}

/// What the leader publishes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LeaderState {
    /// Must equal [`TELEOP_VERSION`].
    pub version: u32,
    /// Increases by one per message (the follower reports the last it used).
    pub seq: u64,
    /// Joint coordinates of the leader model, in its order (the Panda: 7 arm joints, 2 fingers).
    pub q: Vec<f64>,
}

/// Why the follower is or is not following.
pub mod status {
    /// Following the leader.
    pub const FOLLOWING: u8 = 0;
    /// No leader message yet: holding at home.
    pub const WAITING: u8 = 1;
    /// No valid leader message for `loop.stale_after_s`: holding still.
    pub const STALE: u8 = 2;
    /// The last leader message was refused (`message` says why); holding until a valid one.
    pub const BAD_LEADER: u8 = 3;
}

/// What the follower publishes every control cycle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FollowerState {
    /// Control cycle count.
    pub cycle: u64,
    /// `seq` of the leader message in use (0 before the first).
    pub leader_seq: u64,
    /// One of [`status`].
    pub status: u8,
    /// Commanded joint positions (rad), the follower model's order.
    pub q: Vec<f64>,
    /// Commanded joint velocities (rad/s).
    pub qd: Vec<f64>,
    /// d_C between the leader and the follower, m.
    pub d_c: f64,
    /// Why the last leader message was refused; empty otherwise.
    pub message: String,
}
