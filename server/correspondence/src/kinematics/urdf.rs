//! Reading a [`KinematicModel`] from URDF via `urdf-rs`. Geometry and meshes are never resolved
//! here (`package://` paths stay strings), so a description without its meshes still loads.

use std::path::Path;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::model::{JointKind, JointLimits, KinematicModel};
use crate::error::{Error, Result};

/// Parses URDF text into `urdf-rs`'s robot. What neither the graph nor the simulation needs
/// (visuals and materials: an empty `<texture/>` makes `urdf-rs` refuse the whole file) never
/// blocks: when the file does not parse as it is, it is parsed again without them, and the
/// second value says what was ignored and why. Unknown tags (xacro leftovers, `<gazebo>`,
/// `<transmission>`) are ignored by `urdf-rs` itself. What breaks the kinematics (a missing link,
/// a bad origin) stays an error.
pub fn read_urdf(text: &str, origin: &str) -> Result<(urdf_rs::Robot, Option<String>)> {
    let malformed = |message: String| Error::MalformedUrdf {
        origin: origin.to_owned(),
        message,
    };
    // The XML layer has panicked on hostile input in the past; a broken file must be an error.
    let parse = |t: &str| match std::panic::catch_unwind(|| urdf_rs::read_from_string(t)) {
        Ok(r) => r.map_err(|e| e.to_string()),
        Err(_) => Err("the XML parser gave up on this input".to_string()),
    };
    let first = match parse(text) {
        Ok(robot) => return Ok((robot, None)),
        Err(e) => e,
    };
    let Some((stripped, dropped)) = without_looks(text) else {
        return Err(malformed(first));
    };
    match parse(&stripped) {
        Ok(robot) if dropped > 0 => Ok((
            robot,
            Some(format!(
                "{origin}: ignored {dropped} <visual>/<material> element(s), which do not parse ({first}); the graph and the simulation use inertials and collisions only"
            )),
        )),
        _ => Err(malformed(first)),
    }
}

/// The URDF without `<visual>` and `<material>` elements, and how many were removed; `None`
/// when the XML itself does not parse.
fn without_looks(text: &str) -> Option<(String, usize)> {
    fn strip(e: &mut xml::Element) -> usize {
        let before = e.children.len();
        e.children.retain(|c| {
            !matches!(c, xml::Xml::ElementNode(x) if x.name == "visual" || x.name == "material")
        });
        let mut removed = before - e.children.len();
        for c in &mut e.children {
            if let xml::Xml::ElementNode(x) = c {
                removed += strip(x);
            }
        }
        removed
    }
    let mut root: xml::Element = text.parse().ok()?;
    let removed = strip(&mut root);
    Some((format!("{root}"), removed))
}

impl KinematicModel {
    /// Reads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_urdf_str(&text, &path.display().to_string())
    }

    /// Parses URDF text; `origin` names it in errors (a path, or `<string>`). What
    /// [`read_urdf`] ignored to read it is dropped here; call that to see it.
    pub fn from_urdf_str(text: &str, origin: &str) -> Result<Self> {
        Self::from_urdf(&read_urdf(text, origin)?.0, origin)
    }

    /// Converts a parsed URDF robot.
    pub fn from_urdf(robot: &urdf_rs::Robot, origin: &str) -> Result<Self> {
        let bad = |message: String| Error::InvalidTree {
            origin: origin.to_owned(),
            message,
        };
        if robot.links.is_empty() {
            return Err(Error::EmptyGraph {
                model: format!("{} ({origin})", robot.name),
            });
        }
        // The builder finds the root itself; the first link is only a placeholder for it.
        let first = &robot.links[0];
        let mut builder = KinematicModel::builder(
            robot.name.clone(),
            first.name.clone(),
            first.inertial.mass.value,
        );
        for link in &robot.links[1..] {
            builder = builder.link(link.name.clone(), link.inertial.mass.value);
        }
        for joint in &robot.joints {
            let name = &joint.name;
            let axis = || {
                let a = Vector3::from(joint.axis.xyz.0);
                Unit::try_new(a, 1e-12)
                    .filter(|_| a.iter().all(|v| v.is_finite()))
                    .ok_or_else(|| {
                        bad(format!(
                            "joint {name:?} has axis {:?}; expected a finite non-zero vector",
                            joint.axis.xyz.0
                        ))
                    })
            };
            let limits = JointLimits {
                lower: joint.limit.lower,
                upper: joint.limit.upper,
                effort: joint.limit.effort,
                velocity: joint.limit.velocity,
            };
            let (kind, limits) = match joint.joint_type {
                urdf_rs::JointType::Fixed => (JointKind::Fixed, None),
                urdf_rs::JointType::Revolute => {
                    (JointKind::Revolute { axis: axis()? }, Some(limits))
                }
                urdf_rs::JointType::Continuous => (JointKind::Continuous { axis: axis()? }, None),
                urdf_rs::JointType::Prismatic => {
                    (JointKind::Prismatic { axis: axis()? }, Some(limits))
                }
                urdf_rs::JointType::Spherical => (JointKind::Spherical, None),
                ref other => {
                    return Err(bad(format!(
                        "joint {name:?} has type {other:?}; supported: revolute, continuous, prismatic, spherical, fixed (the floating base is implied)"
                    )));
                }
            };
            builder = builder.joint(
                name.clone(),
                kind,
                joint.parent.link.clone(),
                joint.child.link.clone(),
                pose(&joint.origin),
                limits,
            );
        }
        builder.build().map_err(|e| match e {
            Error::InvalidTree { message, .. } => Error::InvalidTree {
                origin: origin.to_owned(),
                message,
            },
            other => other,
        })
    }
}

/// URDF origin (xyz, fixed-axis roll-pitch-yaw) as an isometry.
pub fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}
