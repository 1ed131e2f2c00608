//! Kinematics correspondence as inexact graph matching (Le, Pompetzki, Peters, Biess).
//!
//! Two embodiments (robots, human skeletons) become geometric graphs; their correspondence X*
//! solves Lawler's QAP with the factorised affinity of Eq. 2-3; the correspondence divergence
//! d_C = tr(X* D^T) (Eq. 4) then scores how far one embodiment is from imitating the other.
//! Nothing here knows about physics or transport: both the H1 imitation server and the arm
//! teleoperation policy build on this crate.
//!
//! # Layout
//! - [`kinematics`]: kinematic trees from URDF, forward kinematics, configuration gradients.
//! - [`graph`]: embodiment graphs (nodes, edges, degrees, link lengths) and the fixed-joint rule.
//! - [`se3`]: the node distance d^v.
//! - [`affinity`]: K^v, K^e and products with the factorised K.
//! - [`assignment`]: rectangular linear assignment.
//! - [`solver`]: IPFP with several starts and a local search.
//! - [`limbs`]: humanoids matched chain by chain in a canonical pose, with slack (the default).
//! - [`tree_match`]: any two bodies matched as trees, with unmatched nodes on both sides.
//! - [`divergence`]: X*, d_C and its gradient.
//! - [`placement`]: an expert's poses placed in a learner's world (scale, offset, turn).
//! - [`config`]: the TOML configuration.
//! - [`matching`]: the end-to-end entry point, two graphs in, X* and d_C out.
//! - [`synthetic`]: random geometric trees for tests and benchmarks.

#![warn(missing_docs)]

pub mod affinity;
pub mod assignment;
pub mod body_frame;
mod chain_align;
pub mod config;
pub mod divergence;
pub mod error;
pub mod graph;
mod hands;
pub mod kinematics;
pub mod limbs;
pub mod matching;
pub mod placement;
pub mod se3;
mod serial_arms;
pub mod solver;
pub mod synthetic;
mod tree;
mod tree_body;
pub mod tree_match;

pub use affinity::{Affinity, AffinityConfig};
pub use config::{CorrespondenceConfig, Method};
pub use divergence::Correspondence;
pub use error::{Error, Result};
pub use graph::{Embodiment, EmbodimentGraph, FixedJointRule, GraphConfig, GraphTopology};
pub use kinematics::{Configuration, ForwardKinematics, KinematicModel};
pub use matching::{MatchResult, Matcher};
pub use placement::Placement;
pub use se3::PoseMetric;
pub use solver::{Matching, Solver, SolverConfig, Start};
