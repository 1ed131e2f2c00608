//! Teleoperation by correspondence (the paper's first application): a follower arm imitates a
//! leader arm through X*, as a correspondence Riemannian motion policy (Eq. 5) inside RMPflow,
//! while its own RMPs keep it within joint limits and clear of itself and of obstacles.
//!
//! Data flow: leader joint state -> leader graph in the follower's world ([`calibration`]) ->
//! every RMP on the follower's tree ([`leaves`] on [`maps`]) -> pullback and resolve
//! ([`flow`]) -> integrated joint commands ([`follower`]). Free of physics and transport: the
//! `kinecorr teleop` command adds Zenoh, the sim crate a simulated UR10e.
//!
//! # Layout
//! - [`flow`]: RMPflow (task maps, policies, pushforward / pullback / resolve).
//! - [`maps`]: the task maps (identity, joint coordinates, link points, distances).
//! - [`leaves`]: the policies (correspondence, barriers, velocity limit, damping).
//! - [`geometry`]: obstacles and the spheres standing for links.
//! - [`calibration`]: scale, placement and X* of an arm pair.
//! - [`follower`]: the tree of a pair, integrated at the control rate.
//! - [`ik`]: the damped-least-squares baseline.
//! - [`episode`]: leader trajectories played through a follower, measured.
//! - [`scripted`]: the scripted leader.
//! - [`config`]: the teleoperation config file, `configs/teleop.toml` in the repository.

#![warn(missing_docs)]

pub mod calibration;
pub mod config;
pub mod episode;
pub mod error;
pub mod flow;
pub mod follower;
pub mod geometry;
pub mod ik;
pub mod leaves;
pub mod maps;
pub mod scripted;

pub use calibration::{ArmCalibration, CalibrationConfig};
pub use config::TeleopConfig;
pub use error::{Error, Result};
pub use follower::{CycleReport, Follower};
