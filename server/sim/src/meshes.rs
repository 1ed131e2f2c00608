//! Collision meshes as robot packages ship them: `package://` and relative file names resolved
//! once, where the URDF's own path is known, and each mesh (STL, COLLADA, OBJ, read by openrr's
//! `mesh-loader`) simulated as its convex hull (parry) on links that have no primitive shape.
//!
//! Hulls are kept per file and scale for the life of the process: a batch builds one world per
//! environment, and a real package's 35 foot and shin meshes would otherwise be read and hulled
//! once per world.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use rapier3d::parry::shape::SharedShape;
use rapier3d::prelude::Vector;

/// Where `package://NAME/...` and relative mesh names are looked for.
#[derive(Clone, Debug, Default)]
pub struct MeshSearch {
    /// The URDF's folder (relative names, and its ancestors for packages).
    urdf_dir: Option<PathBuf>,
    /// Folders holding packages (`DIR/NAME/...`) or that are one (`DIR` named `NAME`):
    /// `--package-path`, then `ROS_PACKAGE_PATH`.
    package_path: Vec<PathBuf>,
}

impl MeshSearch {
    /// For a URDF read from the file `urdf`, with the user's package folders first and the ROS
    /// convention (`ROS_PACKAGE_PATH`, colon-separated) after them.
    pub fn for_file(urdf: &Path, package_path: &[PathBuf]) -> Self {
        let mut path = package_path.to_vec();
        if let Some(ros) = std::env::var_os("ROS_PACKAGE_PATH") {
            path.extend(std::env::split_paths(&ros));
        }
        Self {
            urdf_dir: urdf.parent().map(|d| {
                if d.as_os_str().is_empty() {
                    PathBuf::from(".")
                } else {
                    d.to_path_buf()
                }
            }),
            package_path: path,
        }
    }

    /// The file a mesh name stands for, or the places looked in.
    pub fn resolve(&self, name: &str) -> Result<PathBuf, Vec<PathBuf>> {
        let mut tried = Vec::new();
        let mut first = |candidates: Vec<PathBuf>| {
            for c in candidates {
                if c.is_file() {
                    return Some(c);
                }
                tried.push(c);
            }
            None
        };
        let found = if let Some(rest) = name.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
            let mut candidates = Vec::new();
            for dir in &self.package_path {
                candidates.push(dir.join(package).join(inner));
                if dir.file_name().is_some_and(|n| n == package) {
                    candidates.push(dir.join(inner));
                }
            }
            // A package's URDF usually sits in its own urdf/ folder: PACKAGE/urdf/robot.urdf.
            for dir in self.urdf_dir.iter().flat_map(|d| d.ancestors()) {
                if dir.file_name().is_some_and(|n| n == package) {
                    candidates.push(dir.join(inner));
                }
                candidates.push(dir.join(package).join(inner));
            }
            first(candidates)
        } else {
            let plain = name.strip_prefix("file://").unwrap_or(name);
            let p = Path::new(plain);
            if p.is_absolute() {
                first(vec![p.to_path_buf()])
            } else {
                first(self.urdf_dir.iter().map(|d| d.join(p)).collect())
            }
        };
        found.ok_or(tried)
    }
}

/// Resolves every collision mesh of `robot` in place to the file it names (an absolute path),
/// so the worlds built from it read them wherever they run. Returns how many were resolved, or
/// an error naming the link, the mesh and every place looked in.
pub fn resolve(robot: &mut urdf_rs::Robot, search: &MeshSearch) -> Result<usize, String> {
    let mut count = 0;
    for link in &mut robot.links {
        for c in &mut link.collision {
            if let urdf_rs::Geometry::Mesh { filename, .. } = &mut c.geometry {
                let file = search.resolve(filename).map_err(|tried| {
                    let tried: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
                    format!(
                        "link {:?}: collision mesh {filename:?} not found (looked for {}); give the folder that holds its package with --package-path, or ROS_PACKAGE_PATH",
                        link.name,
                        if tried.is_empty() { "nowhere: no URDF folder or package path".to_string() } else { tried.join(", ") }
                    )
                })?;
                let absolute = std::path::absolute(&file).unwrap_or(file);
                *filename = absolute.display().to_string();
                count += 1;
            }
        }
    }
    Ok(count)
}

/// A mesh file and its scale (f32 bits), and what reading it gave.
type Hulls = HashMap<(PathBuf, [u32; 3]), Arc<Result<SharedShape, String>>>;

fn hulls() -> &'static Mutex<Hulls> {
    static HULLS: OnceLock<Mutex<Hulls>> = OnceLock::new();
    HULLS.get_or_init(Default::default)
}

/// The convex hull of the mesh in `file` (an absolute path, as [`resolve`] leaves it) scaled by
/// `scale`, read once per process.
pub(crate) fn hull(file: &str, scale: [f64; 3]) -> Result<SharedShape, String> {
    let path = Path::new(file.strip_prefix("file://").unwrap_or(file));
    if !path.is_absolute() {
        return Err(format!(
            "collision mesh {file:?} is not resolved to a file (read the URDF through kinecorr_sim::meshes::resolve, as kinecorr serve and teleop do)"
        ));
    }
    let key = (path.to_path_buf(), scale.map(|s| (s as f32).to_bits()));
    if let Some(h) = hulls().lock().expect("hull cache").get(&key) {
        return (**h).clone();
    }
    let made = read_hull(path, scale);
    let made = Arc::new(made);
    hulls()
        .lock()
        .expect("hull cache")
        .insert(key, made.clone());
    (*made).clone()
}

fn read_hull(path: &Path, scale: [f64; 3]) -> Result<SharedShape, String> {
    let scene = mesh_loader::Loader::default()
        .load(path)
        .map_err(|e| format!("collision mesh {}: {e}", path.display()))?;
    let points: Vec<Vector> = scene
        .meshes
        .iter()
        .flat_map(|m| &m.vertices)
        .map(|v| {
            Vector::new(
                v[0] * scale[0] as f32,
                v[1] * scale[1] as f32,
                v[2] * scale[2] as f32,
            )
        })
        .collect();
    if points.iter().any(|p| !p.is_finite()) {
        return Err(format!(
            "collision mesh {}: a vertex is not finite",
            path.display()
        ));
    }
    SharedShape::convex_hull(&points).ok_or_else(|| {
        format!(
            "collision mesh {}: its {} vertices span no volume (a convex hull needs at least four not in one plane)",
            path.display(),
            points.len()
        )
    })
}
