//! Human motion for Kinecorr: loading mocap (BVH, DeepMimic) into one convention, sampling it at
//! any rate, calibrating a person to a robot (scale, rest alignment, X*), and retargeting a clip to
//! robot joint trajectories by minimising the correspondence divergence.
//!
//! # Layout
//! - [`motion`]: the `Motion` type, convention, interpolation, looping.
//! - [`bvh`], [`deepmimic`]: loaders.
//! - [`calibration`]: scaling, rest alignment, X* between the person and the robot.
//! - [`retarget`]: per-frame minimisation of d_C over the robot's base and joints.
//! - [`contact`]: the person's planted feet as terms of that objective (feet on the ground,
//!   level, kept where they touched down).
//! - [`trajectory`]: the retargeted trajectory file.
//! - [`plausibility`]: root height, foot height and ground penetration of a trajectory.
//! - [`quality`]: where the person's feet are planted, the robot's foot skate, penetration and
//!   float; joint ranges and speeds, jerk; flags past the config's thresholds.
//! - [`settings`]: the retargeting configuration file.

#![warn(missing_docs)]

pub mod bvh;
pub mod calibration;
pub mod contact;
pub mod deepmimic;
pub mod error;
pub mod motion;
pub mod plausibility;
pub mod quality;
pub mod retarget;
pub mod settings;
pub mod trajectory;

pub use bvh::{BvhOptions, load_bvh, parse_bvh};
pub use calibration::{Calibration, CalibrationConfig};
pub use contact::FootContacts;
pub use deepmimic::load_deepmimic;
pub use error::{Error, Result};
pub use motion::{Motion, UpAxis};
pub use plausibility::{MeshLowest, Plausibility, Shapes, plausibility};
pub use quality::{Quality, QualityConfig, quality};
pub use retarget::{RetargetConfig, Retargeter};
pub use settings::RetargetingConfig;
pub use trajectory::Trajectory;
