//! Kinematic trees: the model (links, joints), its construction from URDF, forward kinematics and
//! the reverse pass that turns per-link pose gradients into configuration gradients.

pub use self::fk::{ForwardKinematics, LinkGradient};
pub use self::model::{
    Configuration, Joint, JointKind, JointLimits, KinematicModel, Link, ModelBuilder,
};
pub use self::urdf::{pose as urdf_pose, read_urdf};

mod fk;
mod model;
mod urdf;
