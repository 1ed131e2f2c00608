//! An expert's node poses placed in a learner's world: what a calibration (a person onto a
//! robot, a leader arm onto a follower) fixes once at rest and applies at every frame, so that
//! both applications place poses by the one rule d_C is measured under.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Turn, scale and offset of the expert's positions, and each node's rotation aligned to rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// Expert-to-learner scale.
    pub scale: f64,
    /// Added to the scaled (and turned) positions: the expert's root where the learner's is.
    pub offset: Vector3<f64>,
    /// A turn about the vertical applied first, to positions and rotations (None: none).
    pub turn: Option<UnitQuaternion<f64>>,
    /// Per expert node: the rotation that makes its rest orientation the one d^v compares
    /// against (identity at rest for a robot's frames; its partner's for a leader arm).
    pub alignment: Vec<UnitQuaternion<f64>>,
    /// Per expert node: added to its placed position (empty: nothing added).
    pub anchor: Vec<Vector3<f64>>,
}

impl Placement {
    /// The expert's node poses from its link poses (`node_links[k]`: node k's link), into `out`.
    pub fn place(
        &self,
        link_poses: &[Isometry3<f64>],
        node_links: &[usize],
        out: &mut Vec<Isometry3<f64>>,
    ) {
        out.clear();
        for (k, &link) in node_links.iter().enumerate() {
            let p = match self.turn {
                Some(t) => t * link_poses[link],
                None => link_poses[link],
            };
            let mut v = p.translation.vector * self.scale + self.offset;
            if let Some(a) = self.anchor.get(k) {
                v += a;
            }
            out.push(Isometry3::from_parts(
                Translation3::from(v),
                p.rotation * self.alignment[k],
            ));
        }
    }
}
