//! The retargeted trajectory file: base pose and joint angles per frame, with its rate, joint
//! names and the per-frame residual. JSON, columnar, so Python reads it with one `json.load`.

use std::path::Path;

use kinecorr_correspondence::{Configuration, KinematicModel};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, invalid};

/// Format tag written into every file.
pub const FORMAT: &str = "kinecorr-trajectory/1";

/// A robot trajectory sampled at a fixed rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// Always [`FORMAT`].
    pub format: String,
    /// The robot model's name.
    pub robot: String,
    /// Where the motion came from.
    pub source: String,
    /// Frames per second.
    pub rate_hz: f64,
    /// Joint coordinate names, in the order of `joint_positions` rows.
    pub joint_names: Vec<String>,
    /// Base (root link) position per frame, metres.
    pub base_position: Vec<[f64; 3]>,
    /// Base orientation per frame, quaternion (w, x, y, z).
    pub base_orientation: Vec<[f64; 4]>,
    /// Joint coordinates per frame (radians or metres).
    pub joint_positions: Vec<Vec<f64>>,
    /// Mean matched-node position error per frame, centimetres.
    pub residual_cm: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory for `robot` (one-coordinate joints named by joint, ball joints `_x/_y/_z`).
    pub fn new(robot: &KinematicModel, rate_hz: f64, source: &str) -> Self {
        let mut joint_names = Vec::with_capacity(robot.nq());
        for j in robot.actuated_joints() {
            match j.kind.dof() {
                1 => joint_names.push(j.name.clone()),
                n => {
                    joint_names.extend((0..n).map(|k| format!("{}_{}", j.name, ["x", "y", "z"][k])))
                }
            }
        }
        Self {
            format: FORMAT.into(),
            robot: robot.name().into(),
            source: source.into(),
            rate_hz,
            joint_names,
            base_position: Vec::new(),
            base_orientation: Vec::new(),
            joint_positions: Vec::new(),
            residual_cm: Vec::new(),
        }
    }

    /// Appends a frame.
    pub fn push(&mut self, c: &Configuration, residual_cm: f64) {
        let p = c.base.translation.vector;
        let q = c.base.rotation.quaternion();
        self.base_position.push([p.x, p.y, p.z]);
        self.base_orientation.push([q.w, q.i, q.j, q.k]);
        self.joint_positions.push(c.q.clone());
        self.residual_cm.push(residual_cm);
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.base_position.len()
    }
    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.base_position.is_empty()
    }

    /// Frame `k` as a configuration.
    pub fn configuration(&self, k: usize) -> Configuration {
        let [x, y, z] = self.base_position[k];
        let [w, i, j, kk] = self.base_orientation[k];
        Configuration {
            base: Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_quaternion(Quaternion::new(w, i, j, kk)),
            ),
            q: self.joint_positions[k].clone(),
        }
    }

    /// Writes the file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = serde_json::to_string(self).map_err(|e| invalid("trajectory", e.to_string()))?;
        std::fs::write(path, text).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })
    }

    /// Reads and checks a file (format tag, equal column lengths, finite numbers).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let what = path.display().to_string();
        let t: Self = serde_json::from_str(&text)
            .map_err(|e| invalid(&what, format!("not a trajectory file: {e}")))?;
        if t.format != FORMAT {
            return Err(invalid(
                &what,
                format!("format {:?}: expected {FORMAT:?}", t.format),
            ));
        }
        let n = t.base_position.len();
        if t.base_orientation.len() != n || t.joint_positions.len() != n || t.residual_cm.len() != n
        {
            return Err(invalid(&what, "columns have different lengths"));
        }
        if let Some(k) = t
            .joint_positions
            .iter()
            .position(|q| q.len() != t.joint_names.len() || q.iter().any(|v| !v.is_finite()))
        {
            return Err(invalid(
                &what,
                format!(
                    "frame {k}: expected {} finite joint values",
                    t.joint_names.len()
                ),
            ));
        }
        Ok(t)
    }
}
