//! Teleoperation by correspondence as a library: the follower's control loop, which the
//! `kinecorr teleop` command sets up and runs (`docs/teleop.md`).
//!
//! # Layout
//! - [`leader`]: a leader message checked before it is used; the built-in scripted leader.
//! - [`cycle`]: one control cycle of the follower ([`Teleop`]): the newest valid leader state,
//!   every RMP (or the IK baseline), the follower state to publish, the figures recorded.
//! - [`report`]: the figures of a run (cycle timings, tracking, clearances, frames to draw).
//! - [`run`]: the cycles at the control rate on a Zenoh session.
//!
//! The mathematics (RMPflow, the correspondence RMP, calibration) is `kinecorr-rmp`'s; the
//! URDF clearances and the simulated follower are `kinecorr-sim`'s; this crate only drives them.
#![warn(missing_docs)]

pub mod cycle;
pub mod leader;
pub mod report;
pub mod run;

pub use cycle::{Law, Teleop};
pub use report::Report;
pub use run::run;

/// What can fail while teleoperating.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The follower refused a command (a leader state of the wrong size after checking).
    #[error("follower: {0}")]
    Follower(#[from] kinecorr_rmp::Error),
    /// Zenoh failed to declare or publish.
    #[error("zenoh: {0}")]
    Zenoh(String),
}

/// Teleoperation's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl From<zenoh::Error> for Error {
    fn from(e: zenoh::Error) -> Self {
        Self::Zenoh(e.to_string())
    }
}
