//! Obstacles, and the spheres that stand for the arm's links in the collision RMPs (derived
//! from the URDF's collision primitives).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use kinecorr_correspondence::KinematicModel;

/// An obstacle in the follower's world (`configs/teleop.toml`, `[[obstacle]]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "shape", rename_all = "lowercase")]
pub enum Obstacle {
    /// A ball.
    Sphere {
        /// Centre, m (follower base frame = world).
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
    },
    /// An axis-aligned box.
    Box {
        /// Centre, m.
        center: [f64; 3],
        /// Half the side lengths, m.
        half_extents: [f64; 3],
    },
}

impl Obstacle {
    /// Signed distance from `p` to the surface (negative inside) and the outward unit normal
    /// (the distance's gradient).
    pub fn distance(&self, p: &Vector3<f64>) -> (f64, Vector3<f64>) {
        match self {
            Obstacle::Sphere { center, radius } => {
                let d = p - Vector3::from(*center);
                let n = d.norm();
                let dir = if n > 1e-12 { d / n } else { Vector3::z() };
                (n - radius, dir)
            }
            Obstacle::Box {
                center,
                half_extents,
            } => {
                let d = p - Vector3::from(*center);
                let h = Vector3::from(*half_extents);
                let q = d.abs() - h;
                let outside = q.map(|v| v.max(0.0));
                let out_norm = outside.norm();
                if out_norm > 0.0 {
                    let g = outside.component_mul(&d.map(|v| v.signum())) / out_norm;
                    (out_norm, g)
                } else {
                    // Inside: the nearest face.
                    let k = q.imax();
                    let mut g = Vector3::zeros();
                    g[k] = d[k].signum();
                    (q[k], g)
                }
            }
        }
    }

    /// Checks sizes; the message names what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Obstacle::Sphere { center, radius } if finite(center) && *radius > 0.0 => Ok(()),
            Obstacle::Box {
                center,
                half_extents,
            } if finite(center) && half_extents.iter().all(|h| h.is_finite() && *h > 0.0) => Ok(()),
            o => Err(format!(
                "{o:?}: expected a finite centre and positive sizes"
            )),
        }
    }
}

/// A sphere fixed to a link: (link index, centre in the link frame, radius).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkSphere {
    /// Link index in the model.
    pub link: usize,
    /// Centre in the link's frame, m.
    pub center: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
}

/// A collision mesh as the box around it along its principal axes: its centre and rotation in
/// the mesh frame and its size. `None` when the file cannot be read (its name not resolved to a
/// file: `kinecorr_sim::meshes::resolve`) or holds no vertex.
fn mesh_box(filename: &str, scale: [f64; 3]) -> Option<(Isometry3<f64>, [f64; 3])> {
    let path = std::path::Path::new(filename.strip_prefix("file://").unwrap_or(filename));
    if !path.is_absolute() {
        return None;
    }
    let scene = mesh_loader::Loader::default().load(path).ok()?;
    // Each vertex once (STL repeats a corner in every triangle that meets there, which would
    // lean the principal axes towards the corners that many triangles share).
    let mut seen = std::collections::BTreeSet::new();
    let points: Vec<Vector3<f64>> = scene
        .meshes
        .iter()
        .flat_map(|m| &m.vertices)
        .filter(|v| seen.insert(v.map(f32::to_bits)))
        .map(|v| {
            Vector3::new(
                v[0] as f64 * scale[0],
                v[1] as f64 * scale[1],
                v[2] as f64 * scale[2],
            )
        })
        .filter(|p| p.iter().all(|x| x.is_finite()))
        .collect();
    if points.is_empty() {
        return None;
    }
    let mean = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let cov = points
        .iter()
        .map(|p| (p - mean) * (p - mean).transpose())
        .sum::<nalgebra::Matrix3<f64>>();
    let mut axes = cov.symmetric_eigen().eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &-axes.column(2));
    }
    let rotation = nalgebra::Rotation3::from_matrix_unchecked(axes);
    let local: Vec<Vector3<f64>> = points
        .iter()
        .map(|p| rotation.inverse() * (p - mean))
        .collect();
    let lo = local
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(p));
    let hi = local
        .iter()
        .fold(Vector3::repeat(f64::NEG_INFINITY), |a, p| a.sup(p));
    let centre = mean + rotation * ((lo + hi) / 2.0);
    let size = hi - lo;
    Some((
        Isometry3::from_parts(
            Translation3::from(centre),
            UnitQuaternion::from_rotation_matrix(&rotation),
        ),
        [size.x, size.y, size.z],
    ))
}

/// Spheres standing for every collision shape of `urdf`'s links: a sphere stays itself, a
/// cylinder or capsule becomes a row of spheres of its radius along its axis (at most one radius
/// apart, so the row's waist stays within 13% of the radius), a box a row along its longest side
/// with half its second-longest side as radius, and a mesh (its file resolved) is taken as the box
/// around it along its principal axes. Meshes that cannot be read are skipped (their links are
/// returned).
pub fn link_spheres(
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
) -> (Vec<LinkSphere>, Vec<String>) {
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for link in &urdf.links {
        let Some(index) = model.link_index(&link.name) else {
            continue;
        };
        for c in &link.collision {
            let pose = kinecorr_correspondence::kinematics::urdf_pose(&c.origin);
            // A row of spheres along `axis` of the frame `at`, at most one radius apart.
            let row = |at: &Isometry3<f64>,
                       half: f64,
                       radius: f64,
                       axis: Vector3<f64>,
                       out: &mut Vec<LinkSphere>| {
                let count = ((2.0 * half / radius.max(1e-6)).ceil() as usize).max(1);
                for k in 0..=count {
                    let t = -half + 2.0 * half * k as f64 / count as f64;
                    out.push(LinkSphere {
                        link: index,
                        center: (at * nalgebra::Point3::from(axis * t)).coords,
                        radius,
                    });
                }
            };
            // A box: the row along its longest side, half its second-longest side the radius.
            let along_box = |at: &Isometry3<f64>, size: &[f64; 3], out: &mut Vec<LinkSphere>| {
                let mut axes = [0usize, 1, 2];
                axes.sort_by(|a, b| size[*b].total_cmp(&size[*a]));
                let radius = 0.5 * size[axes[1]];
                let half = (0.5 * size[axes[0]] - radius).max(0.0);
                row(at, half, radius, Vector3::ith(axes[0], 1.0), out)
            };
            match &c.geometry {
                urdf_rs::Geometry::Sphere { radius } => out.push(LinkSphere {
                    link: index,
                    center: pose.translation.vector,
                    radius: *radius,
                }),
                urdf_rs::Geometry::Cylinder { radius, length }
                | urdf_rs::Geometry::Capsule { radius, length } => {
                    row(&pose, length / 2.0, *radius, Vector3::z(), &mut out)
                }
                urdf_rs::Geometry::Box { size } => along_box(&pose, &size.0, &mut out),
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    match mesh_box(filename, scale.map_or([1.0; 3], |s| s.0)) {
                        Some((frame, size)) => along_box(&(pose * frame), &size, &mut out),
                        None => skipped.push(link.name.clone()),
                    }
                }
            }
        }
    }
    (out, skipped)
}
