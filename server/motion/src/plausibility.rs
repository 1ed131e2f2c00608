//! Whether a retargeted trajectory is physically plausible before any physics sees it: the root's
//! height, how high the feet are, how deep any collision shape goes into the ground (z = 0). A
//! clip whose feet sink 10 cm or float all the way is one the policy cannot follow, and it is
//! cheaper to see that in the retargeting report than after an hour of training.

use kinecorr_correspondence::kinematics::urdf_pose;
use kinecorr_correspondence::{ForwardKinematics, KinematicModel};
use nalgebra::{Isometry3, Vector3};
use serde::Serialize;

use crate::trajectory::Trajectory;

/// Ground penetration below this counts (numerical slack of the fit), metres.
const PENETRATION_SLACK: f64 = 0.01;
/// A frame whose feet are all higher than this is airborne, metres.
const AIRBORNE: f64 = 0.05;

/// Figures of one trajectory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plausibility {
    /// The base's height: min, mean, max, metres.
    pub root_height_m: [f64; 3],
    /// The lower foot's lowest point per frame: min and max over frames, metres (a walk on the
    /// ground has min near 0).
    pub foot_height_m: [f64; 2],
    /// Deepest point of any collision shape below the ground, centimetres (0 when none is).
    pub penetration_cm_max: f64,
    /// Frames in which some shape is more than 1 cm below the ground.
    pub frames_penetrating: usize,
    /// Frames in which both feet are more than 5 cm above the ground.
    pub frames_airborne: usize,
}

/// Where a link's shapes meet the ground at a pose: the lowest point (world frame) of its mesh
/// collisions, or None (a caller with a geometry library gives it: `kinecorr_sim::GroundProbe`).
pub type MeshLowest = Box<dyn Fn(usize, &Isometry3<f64>) -> Option<Vector3<f64>> + Send + Sync>;

/// The lowest world height of each link's collision shapes: primitives (boxes, cylinders on
/// their local z axis, spheres) here, meshes through [`Shapes::with_meshes`]; a link with neither
/// counts by its origin.
pub struct Shapes {
    /// Per link: (shape pose in the link frame, lowest-point rule).
    by_link: Vec<Vec<(Isometry3<f64>, Shape)>>,
    /// Links whose collisions are meshes only.
    meshed: Vec<bool>,
    meshes: Option<MeshLowest>,
}

#[derive(Clone, Copy)]
enum Shape {
    Point,
    Sphere(f64),
    Box(Vector3<f64>),
    Cylinder { radius: f64, half_length: f64 },
}

impl Shape {
    /// The lowest point of this shape at world pose `pose` (a box's lowest corner; of a flat
    /// face or a level cylinder's line, its middle).
    fn lowest(&self, pose: &Isometry3<f64>) -> Vector3<f64> {
        let c = pose.translation.vector;
        let r = pose.rotation.to_rotation_matrix();
        let (m, row) = (r.matrix(), r.matrix().row(2));
        // -1 towards a side whose axis points up, +1 down, 0 for an axis lying flat.
        let down = |i: usize| -row[i].signum() * f64::from(u8::from(row[i].abs() > 1e-12));
        match *self {
            Shape::Point => c,
            Shape::Sphere(radius) => c - Vector3::z() * radius,
            Shape::Box(half) => {
                c + (0..3)
                    .map(|i| m.column(i) * (down(i) * half[i]))
                    .sum::<Vector3<f64>>()
            }
            Shape::Cylinder {
                radius,
                half_length,
            } => {
                let axis = m.column(2).into_owned();
                // The rim's lowest point: down the axis to the lower cap, then down its face.
                let across = -(Vector3::z() - axis * axis.z);
                let across = if across.norm() > 1e-12 {
                    across.normalize() * radius
                } else {
                    Vector3::zeros()
                };
                c + axis * (down(2) * half_length) + across
            }
        }
    }
}

impl Shapes {
    /// The primitives of `urdf`'s collisions, per link of `model`.
    pub fn new(model: &KinematicModel, urdf: &urdf_rs::Robot) -> Self {
        let mut by_link: Vec<Vec<(Isometry3<f64>, Shape)>> = vec![Vec::new(); model.links().len()];
        let mut meshed = vec![false; model.links().len()];
        for link in &urdf.links {
            let Some(k) = model.link_index(&link.name) else {
                continue;
            };
            for c in &link.collision {
                let pose = urdf_pose(&c.origin);
                let shape = match &c.geometry {
                    urdf_rs::Geometry::Box { size } => Shape::Box(Vector3::from(size.0) / 2.0),
                    urdf_rs::Geometry::Sphere { radius } => Shape::Sphere(*radius),
                    urdf_rs::Geometry::Cylinder { radius, length }
                    | urdf_rs::Geometry::Capsule { radius, length } => Shape::Cylinder {
                        radius: *radius,
                        half_length: length / 2.0,
                    },
                    _ => {
                        meshed[k] = true;
                        continue;
                    }
                };
                by_link[k].push((pose, shape));
            }
        }
        for (k, shapes) in by_link.iter_mut().enumerate() {
            meshed[k] &= shapes.is_empty();
            if shapes.is_empty() {
                shapes.push((Isometry3::identity(), Shape::Point));
            }
        }
        Self {
            by_link,
            meshed,
            meshes: None,
        }
    }

    /// Links whose collisions are meshes only are measured by `lowest` (their hulls).
    pub fn with_meshes(mut self, lowest: MeshLowest) -> Self {
        self.meshes = Some(lowest);
        self
    }

    /// The link's lowest world height at `pose`.
    pub(crate) fn lowest(&self, link: usize, pose: &Isometry3<f64>) -> f64 {
        self.lowest_point(link, pose).z
    }

    /// The link's lowest point (world frame) at `pose`: it moves with the link, so the height's
    /// gradient is that of a point fixed on the link (`crate::contact`).
    pub(crate) fn lowest_point(&self, link: usize, pose: &Isometry3<f64>) -> Vector3<f64> {
        if self.meshed[link]
            && let Some(p) = self.meshes.as_ref().and_then(|m| m(link, pose))
        {
            return p;
        }
        let mut best = Vector3::repeat(f64::INFINITY);
        for (local, s) in &self.by_link[link] {
            let p = s.lowest(&(pose * local));
            if p.z < best.z {
                best = p;
            }
        }
        best
    }
}

/// The figures of `trajectory` for `model` (`shapes`: its collision shapes); `feet`
/// are link-name patterns (a link is a foot when its name contains one, ignoring case, so H1's
/// `ankle` finds JVRC-1's `R_ANKLE_P_S`; none found: the lowest link of each frame).
pub fn plausibility(
    trajectory: &Trajectory,
    model: &KinematicModel,
    shapes: &Shapes,
    feet: &[String],
) -> Plausibility {
    let foot_links: Vec<usize> = model
        .links()
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let name = l.name.to_lowercase();
            feet.iter().any(|p| name.contains(&p.to_lowercase()))
        })
        .map(|(k, _)| k)
        .collect();
    let mut fk = ForwardKinematics::new(model);
    let (mut root, mut foot) = (
        [f64::INFINITY, 0.0, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    let (mut deepest, mut penetrating, mut airborne) = (0.0_f64, 0, 0);
    for k in 0..trajectory.len() {
        let c = trajectory.configuration(k);
        fk.update(model, &c);
        let z = c.base.translation.vector.z;
        root = [root[0].min(z), root[1] + z, root[2].max(z)];
        let low: Vec<f64> = (0..model.links().len())
            .map(|l| shapes.lowest(l, &fk.link_poses[l]))
            .collect();
        let lowest = low.iter().copied().fold(f64::INFINITY, f64::min);
        let feet_low = if foot_links.is_empty() {
            lowest
        } else {
            foot_links
                .iter()
                .map(|&l| low[l])
                .fold(f64::INFINITY, f64::min)
        };
        foot = [foot[0].min(feet_low), foot[1].max(feet_low)];
        deepest = deepest.max(-lowest);
        penetrating += usize::from(lowest < -PENETRATION_SLACK);
        airborne += usize::from(feet_low > AIRBORNE);
    }
    root[1] /= trajectory.len().max(1) as f64;
    Plausibility {
        root_height_m: root,
        foot_height_m: foot,
        penetration_cm_max: 100.0 * deepest.max(0.0),
        frames_penetrating: penetrating,
        frames_airborne: airborne,
    }
}
