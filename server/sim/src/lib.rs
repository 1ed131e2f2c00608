//! Kinecorr's physics: a URDF robot (the Unitree H1 by default) as a rapier3d multibody with
//! PD joints (implicit springs or force-based motors) on a ground plane.
//!
//! # Layout
//! - [`config`]: time step, solver passes, friction, gains, collisions.
//! - [`robot_world`]: the world of one robot: stepping it, reading the state; `build.rs` holds
//!   the stages that build it (world, ground, bodies, colliders, joints).
//! - [`clearance`]: distances of a robot's collision shapes to obstacles and to itself.

#![warn(missing_docs)]

mod build;
pub mod clearance;
pub mod config;
pub mod error;
pub mod meshes;
pub mod robot_world;

pub use clearance::{Clearance, GroundProbe, ObstacleShape, lowest_point};
pub use config::{Gains, PdModel, PhysicsConfig};
pub use error::{Error, Result};
pub use robot_world::{RobotState, RobotWorld};
