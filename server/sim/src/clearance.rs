//! Clearance of a robot measured with its URDF's collision shapes (parry, rapier's geometry):
//! the smallest distance to obstacles and between links that are not neighbours, negative
//! inside (penetration depth). What the teleoperation benchmark reports, independent of the
//! spheres the RMPs approximate the links with.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::parry::query;
use rapier3d::parry::shape::SharedShape;
use rapier3d::prelude::*;

use kinecorr_correspondence::KinematicModel;

use crate::robot_world::pose;

/// An obstacle (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObstacleShape {
    /// A ball: centre and radius, m.
    Ball([f64; 3], f64),
    /// An axis-aligned box: centre and half extents, m.
    Cuboid([f64; 3], [f64; 3]),
}

/// The collision shapes of a robot and what to measure between them.
pub struct Clearance {
    /// (link, shape, pose in the link frame).
    shapes: Vec<(usize, SharedShape, Isometry3<f64>)>,
    pairs: Vec<(usize, usize)>,
    obstacles: Vec<(SharedShape, Isometry3<f64>)>,
}

/// A URDF collision primitive as a parry shape and its pose in the link frame (parry's
/// cylinders run along Y, URDF's along Z); `None` for a mesh.
fn urdf_shape(c: &urdf_rs::Collision) -> Option<(SharedShape, Isometry3<f64>)> {
    let at = kinecorr_correspondence::kinematics::urdf_pose(&c.origin);
    Some(match &c.geometry {
        urdf_rs::Geometry::Box { size } => {
            let [x, y, z] = size.0;
            (
                SharedShape::cuboid(x as f32 / 2.0, y as f32 / 2.0, z as f32 / 2.0),
                at,
            )
        }
        urdf_rs::Geometry::Cylinder { radius, length } => (
            SharedShape::cylinder(*length as f32 / 2.0, *radius as f32),
            at * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        ),
        urdf_rs::Geometry::Capsule { radius, length } => (
            SharedShape::capsule_z(*length as f32 / 2.0, *radius as f32),
            at,
        ),
        urdf_rs::Geometry::Sphere { radius } => (SharedShape::ball(*radius as f32), at),
        urdf_rs::Geometry::Mesh { .. } => return None,
    })
}

/// A link's collision shapes and their poses in the link frame: its primitives, or, for a link
/// with none, the convex hulls of its collision meshes (`meshes.rs`; their files resolved).
pub(crate) fn link_shapes(
    link: &urdf_rs::Link,
) -> std::result::Result<Vec<(SharedShape, Isometry3<f64>)>, String> {
    let primitives: Vec<_> = link.collision.iter().filter_map(urdf_shape).collect();
    if !primitives.is_empty() {
        return Ok(primitives);
    }
    let mut hulls = Vec::new();
    for c in &link.collision {
        if let urdf_rs::Geometry::Mesh { filename, scale } = &c.geometry {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            let hull = crate::meshes::hull(filename, scale)
                .map_err(|e| format!("link {:?}: {e}", link.name))?;
            hulls.push((
                hull,
                kinecorr_correspondence::kinematics::urdf_pose(&c.origin),
            ));
        }
    }
    Ok(hulls)
}

/// A link's collision shapes, read once (`link_shapes`), and their lowest point at any pose of
/// the link: where a foot touches the ground, a box's corner or a mesh hull's vertex, so that a
/// caller can take the gradient of its height (the point moves with the link).
pub struct GroundProbe {
    shapes: Vec<(SharedShape, Isometry3<f64>)>,
}

impl GroundProbe {
    /// The probe of `link` (its mesh file names resolved), or None when it has no collision
    /// shape; an unreadable mesh is an error naming it.
    pub fn new(link: &urdf_rs::Link) -> std::result::Result<Option<Self>, String> {
        let shapes = link_shapes(link)?;
        Ok((!shapes.is_empty()).then_some(Self { shapes }))
    }

    /// The lowest point (world frame) of the shapes with the link at `at`.
    pub fn lowest(&self, at: &Isometry3<f64>) -> Vector3<f64> {
        let mut best = Vector3::repeat(f64::INFINITY);
        for (shape, local) in &self.shapes {
            let p = at * local;
            let down = p.rotation.inverse() * -Vector3::z();
            let point = match shape.as_support_map() {
                Some(s) => {
                    let v = s.local_support_point(Vector::new(
                        down.x as f32,
                        down.y as f32,
                        down.z as f32,
                    ));
                    p * nalgebra::Point3::new(v.x as f64, v.y as f64, v.z as f64)
                }
                // Not convex (no support map): the box around it, under its centre.
                None => {
                    let b = shape.compute_aabb(&pose(&p));
                    let c = b.center();
                    nalgebra::Point3::new(c.x as f64, c.y as f64, b.mins.z as f64)
                }
            };
            if point.z < best.z {
                best = point.coords;
            }
        }
        best
    }
}

/// The lowest height (world z) of a link's collision shapes with the link at `at`, or None
/// when it has none: where a foot's sole is, whatever its shapes (a box, a mesh's hull).
pub fn lowest_point(
    link: &urdf_rs::Link,
    at: &Isometry3<f64>,
) -> std::result::Result<Option<f64>, String> {
    Ok(link_shapes(link)?
        .iter()
        .map(|(shape, local)| shape.compute_aabb(&pose(&(at * local))).mins.z as f64)
        .reduce(f64::min))
}

fn signed_distance(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    let d = query::distance(p1, s1.as_ref(), p2, s2.as_ref())
        .map(|d| d.distance as f64)
        .unwrap_or(f64::INFINITY);
    if d > 0.0 {
        return d;
    }
    query::contact(p1, s1.as_ref(), p2, s2.as_ref(), 0.0)
        .ok()
        .flatten()
        .map(|c| c.dist as f64)
        .unwrap_or(0.0)
}

impl Clearance {
    /// Shapes of `urdf`'s links (primitives, or for a link with none its meshes' convex hulls:
    /// resolve the file names first, `meshes::resolve`), link pairs more than `skip_neighbours`
    /// moving joints apart, and `obstacles`. An unreadable mesh is an error naming it.
    pub fn new(
        model: &KinematicModel,
        urdf: &urdf_rs::Robot,
        skip_neighbours: usize,
        obstacles: &[ObstacleShape],
    ) -> std::result::Result<Self, String> {
        let mut shapes = Vec::new();
        for link in &urdf.links {
            let Some(index) = model.link_index(&link.name) else {
                continue;
            };
            for (shape, local) in link_shapes(link)? {
                shapes.push((index, shape, local));
            }
        }
        let mut pairs = Vec::new();
        for a in 0..shapes.len() {
            for b in a + 1..shapes.len() {
                if model.moving_joints_between(shapes[a].0, shapes[b].0) > skip_neighbours {
                    pairs.push((a, b));
                }
            }
        }
        let obstacles = obstacles
            .iter()
            .map(|o| match *o {
                ObstacleShape::Ball(c, r) => (
                    SharedShape::ball(r as f32),
                    Isometry3::translation(c[0], c[1], c[2]),
                ),
                ObstacleShape::Cuboid(c, h) => (
                    SharedShape::cuboid(h[0] as f32, h[1] as f32, h[2] as f32),
                    Isometry3::translation(c[0], c[1], c[2]),
                ),
            })
            .collect();
        Ok(Self {
            shapes,
            pairs,
            obstacles,
        })
    }

    /// Stops watching the link pairs whose shapes already touch or overlap at `link_poses` (a
    /// rest pose): there they are the design (a hip's links nested in the pelvis's box), not a
    /// collision to count.
    pub fn without_pairs_touching_at(mut self, link_poses: &[Isometry3<f64>]) -> Self {
        let world: Vec<Pose> = self
            .shapes
            .iter()
            .map(|(l, _, local)| pose(&(link_poses[*l] * local)))
            .collect();
        let shapes = &self.shapes;
        self.pairs.retain(|&(a, b)| {
            signed_distance(&world[a], &shapes[a].1, &world[b], &shapes[b].1) > 0.0
        });
        self
    }

    /// Link pairs watched.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Collision shapes found.
    pub fn shape_count(&self) -> usize {
        self.shapes.len()
    }

    /// (smallest distance to an obstacle, smallest distance between watched links), m, at the
    /// given link poses (indexed like the model's links); infinite where there is nothing.
    pub fn distances(&self, link_poses: &[Isometry3<f64>]) -> (f64, f64) {
        let world: Vec<Pose> = self
            .shapes
            .iter()
            .map(|(l, _, local)| pose(&(link_poses[*l] * local)))
            .collect();
        let mut obstacle = f64::INFINITY;
        for (k, (_, s, _)) in self.shapes.iter().enumerate() {
            for (o, at) in &self.obstacles {
                obstacle = obstacle.min(signed_distance(&world[k], s, &pose(at), o));
            }
        }
        let mut own = f64::INFINITY;
        for &(a, b) in &self.pairs {
            own = own.min(signed_distance(
                &world[a],
                &self.shapes[a].1,
                &world[b],
                &self.shapes[b].1,
            ));
        }
        (obstacle, own)
    }
}
