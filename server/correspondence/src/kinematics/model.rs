//! The kinematic model: links joined by joints in a tree, independent of any file format.

use nalgebra::{Isometry3, Unit, Vector3};

use crate::error::{Error, Result};

/// How a joint moves its child link relative to its parent.
#[derive(Clone, Debug, PartialEq)]
pub enum JointKind {
    /// Rigid attachment, no coordinate.
    Fixed,
    /// Rotation about an axis (joint frame), one coordinate in radians, limited.
    Revolute {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Unlimited rotation about an axis, one coordinate in radians.
    Continuous {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Translation along an axis, one coordinate in metres.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Ball joint, three coordinates: a rotation vector (axis times angle) in the joint frame.
    Spherical,
}

impl JointKind {
    /// Number of configuration coordinates this joint takes.
    pub fn dof(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Spherical => 3,
            _ => 1,
        }
    }
}

/// Position, effort and velocity limits of a joint (URDF units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Maximum effort (N m or N).
    pub effort: f64,
    /// Maximum speed (rad/s or m/s).
    pub velocity: f64,
}

/// A rigid body of the tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name from the description.
    pub name: String,
    /// Mass in kg; 0 when the description gives no inertial.
    pub mass: f64,
    /// The joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// A point with no body (motion capture's End Sites): never where a limb ends in the graph.
    pub marker: bool,
}

/// A joint of the tree. Its frame is `parent link frame * origin`; the child link frame is the
/// joint frame moved by the joint's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name from the description.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Limits, where the description gives them.
    pub limits: Option<JointLimits>,
    /// Index of the joint's first coordinate in [`Configuration::q`].
    pub q_offset: usize,
}

/// A tree of links and joints. Joints are stored parents first, so one forward pass computes all
/// link poses.
#[derive(Clone, Debug)]
pub struct KinematicModel {
    name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    root: usize,
    nq: usize,
}

/// A configuration: the floating base pose (the root link in the world) and the joint coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Configuration {
    /// Root link pose in the world.
    pub base: Isometry3<f64>,
    /// Joint coordinates, laid out by [`Joint::q_offset`].
    pub q: Vec<f64>,
}

impl KinematicModel {
    /// Starts a model with its first link (any link; [`ModelBuilder::build`] finds the root).
    pub fn builder(
        name: impl Into<String>,
        first_link: impl Into<String>,
        first_mass: f64,
    ) -> ModelBuilder {
        ModelBuilder {
            name: name.into(),
            links: vec![(first_link.into(), first_mass, false)],
            joints: Vec::new(),
        }
    }

    /// Whether link `link` is `top` or hangs below it in the tree (a foot below its ankle).
    pub fn is_below(&self, link: usize, top: usize) -> bool {
        let mut l = link;
        loop {
            if l == top {
                return true;
            }
            match self.links[l].parent_joint {
                Some(j) => l = self.joints[j].parent,
                None => return false,
            }
        }
    }

    /// Moving joints on the tree path between links `a` and `b` (fixed joints weld links into
    /// one body and do not count): 0 within a body, 1 for a joint's two sides.
    pub fn moving_joints_between(&self, a: usize, b: usize) -> usize {
        let up = |mut l: usize| {
            let mut path = vec![l];
            while let Some(j) = self.links[l].parent_joint {
                l = self.joints[j].parent;
                path.push(l);
            }
            path
        };
        let (pa, pb) = (up(a), up(b));
        // Both paths end at the root, so they meet.
        let ca = pa
            .iter()
            .position(|x| pb.contains(x))
            .unwrap_or(pa.len() - 1);
        let cb = pb.iter().position(|&x| x == pa[ca]).unwrap_or(pb.len() - 1);
        let moving = |path: &[usize]| {
            path.iter()
                .filter(|&&l| {
                    self.links[l]
                        .parent_joint
                        .is_some_and(|j| self.joints[j].kind.dof() > 0)
                })
                .count()
        };
        moving(&pa[..ca]) + moving(&pb[..cb])
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// All links; index 0 is not necessarily the root, see [`Self::root`].
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// All joints, parents before children.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// Index of the root link.
    pub fn root(&self) -> usize {
        self.root
    }
    /// Number of joint coordinates.
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Joints that move (have coordinates).
    pub fn actuated_joints(&self) -> impl Iterator<Item = &Joint> {
        self.joints.iter().filter(|j| j.kind.dof() > 0)
    }
    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| Error::UnknownJoint {
                model: self.name.clone(),
                name: name.to_owned(),
            })
    }
    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
    /// Total mass of all links.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// The same tree with every joint origin's translation multiplied by `factor` (a skeleton
    /// described at another scale, or a person scaled to a robot). Masses are unchanged.
    pub fn scaled(&self, factor: f64) -> Self {
        let mut out = self.clone();
        for j in &mut out.joints {
            j.origin.translation.vector *= factor;
        }
        out
    }

    /// Base at the world origin, all coordinates zero.
    pub fn zero_configuration(&self) -> Configuration {
        Configuration {
            base: Isometry3::identity(),
            q: vec![0.0; self.nq],
        }
    }

    /// Checks that a configuration fits this model and holds only finite numbers.
    pub fn check_configuration(&self, config: &Configuration) -> Result<()> {
        if config.q.len() != self.nq {
            return Err(Error::ConfigurationLength {
                model: self.name.clone(),
                expected: self.nq,
                got: config.q.len(),
            });
        }
        if let Some(k) = config.q.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidConfiguration {
                model: self.name.clone(),
                message: format!(
                    "coordinate {k} is {}; expected a finite number",
                    config.q[k]
                ),
            });
        }
        let mut base = config
            .base
            .translation
            .vector
            .iter()
            .chain(config.base.rotation.coords.iter());
        if base.any(|v| !v.is_finite()) {
            return Err(Error::InvalidConfiguration {
                model: self.name.clone(),
                message: "the base pose is not finite".into(),
            });
        }
        Ok(())
    }

    /// Sets the coordinate(s) of joint `name` in `config`.
    pub fn set_joint(&self, config: &mut Configuration, name: &str, values: &[f64]) -> Result<()> {
        let joint = &self.joints[self.joint_index(name)?];
        if values.len() != joint.kind.dof() {
            return Err(Error::ConfigurationLength {
                model: format!("{} joint {name}", self.name),
                expected: joint.kind.dof(),
                got: values.len(),
            });
        }
        config.q[joint.q_offset..joint.q_offset + values.len()].copy_from_slice(values);
        Ok(())
    }
}

/// A joint as given to the builder: name, kind, parent and child link names, origin, limits.
type JointSpec = (
    String,
    JointKind,
    String,
    String,
    Isometry3<f64>,
    Option<JointLimits>,
);

/// Collects links and joints, then checks that they form one tree ([`ModelBuilder::build`]).
#[derive(Clone, Debug)]
#[must_use]
pub struct ModelBuilder {
    name: String,
    links: Vec<(String, f64, bool)>,
    joints: Vec<JointSpec>,
}

impl ModelBuilder {
    /// Adds a link (mass in kg; 0 for a massless frame).
    pub fn link(mut self, name: impl Into<String>, mass: f64) -> Self {
        self.links.push((name.into(), mass, false));
        self
    }

    /// Adds a massless marker link: a point with no body (a motion-capture End Site).
    pub fn marker(mut self, name: impl Into<String>) -> Self {
        self.links.push((name.into(), 0.0, true));
        self
    }

    /// Adds a joint from `parent` to `child` (link names) with its frame in the parent link frame.
    pub fn joint(
        mut self,
        name: impl Into<String>,
        kind: JointKind,
        parent: impl Into<String>,
        child: impl Into<String>,
        origin: Isometry3<f64>,
        limits: Option<JointLimits>,
    ) -> Self {
        self.joints.push((
            name.into(),
            kind,
            parent.into(),
            child.into(),
            origin,
            limits,
        ));
        self
    }

    /// Checks the tree (unique names, one parent per link, one root, no cycles, finite numbers)
    /// and orders joints parents first. The root is the one link that is no joint's child; the
    /// first link given is only a hint used when a single-link model has no joints.
    pub fn build(self) -> Result<KinematicModel> {
        let origin = self.name.clone();
        let bad = |message: String| Error::InvalidTree {
            origin: origin.clone(),
            message,
        };
        let mut links: Vec<Link> = Vec::with_capacity(self.links.len());
        for (name, mass, marker) in &self.links {
            if links.iter().any(|l| &l.name == name) {
                return Err(bad(format!("link {name:?} is defined twice")));
            }
            if !mass.is_finite() || *mass < 0.0 {
                return Err(bad(format!(
                    "link {name:?} has mass {mass}; expected a finite value >= 0"
                )));
            }
            links.push(Link {
                name: name.clone(),
                mass: *mass,
                parent_joint: None,
                marker: *marker,
            });
        }
        let find = |name: &str, joint: &str, role: &str| {
            links.iter().position(|l| l.name == name).ok_or_else(|| {
                bad(format!(
                    "joint {joint:?} names {role} link {name:?}, which does not exist"
                ))
            })
        };
        let mut raw: Vec<RawJoint> = Vec::with_capacity(self.joints.len());
        for (name, kind, parent, child, pose, limits) in &self.joints {
            if raw
                .iter()
                .any(|(n, ..): &(String, _, _, _, _, _)| n == name)
            {
                return Err(bad(format!("joint {name:?} is defined twice")));
            }
            let p = find(parent, name, "parent")?;
            let c = find(child, name, "child")?;
            if p == c {
                return Err(bad(format!(
                    "joint {name:?} joins link {parent:?} to itself"
                )));
            }
            let finite = pose
                .translation
                .vector
                .iter()
                .chain(pose.rotation.coords.iter())
                .all(|v| v.is_finite());
            if !finite {
                return Err(bad(format!("joint {name:?} has a non-finite origin")));
            }
            if let Some(l) = limits
                && (l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper)
            {
                return Err(bad(format!(
                    "joint {name:?} has limits [{}, {}]; expected lower <= upper",
                    l.lower, l.upper
                )));
            }
            raw.push((name.clone(), kind.clone(), p, c, *pose, *limits));
        }
        for (j, (name, _, _, c, _, _)) in raw.iter().enumerate() {
            if let Some(other) = links[*c].parent_joint {
                return Err(bad(format!(
                    "link {:?} is the child of both {:?} and {name:?}",
                    links[*c].name, raw[other].0
                )));
            }
            links[*c].parent_joint = Some(j);
        }
        let (root, order) = parents_first(&links, &raw).map_err(bad)?;
        let mut joints = Vec::with_capacity(raw.len());
        let mut nq = 0;
        for (new_index, &j) in order.iter().enumerate() {
            let (name, kind, parent, child, origin, limits) = raw[j].clone();
            links[child].parent_joint = Some(new_index);
            let dof = kind.dof();
            joints.push(Joint {
                name,
                kind,
                parent,
                child,
                origin,
                limits,
                q_offset: nq,
            });
            nq += dof;
        }
        Ok(KinematicModel {
            name: self.name,
            links,
            joints,
            root,
            nq,
        })
    }
}

/// A joint as `ModelBuilder::build` has checked it: name, kind, parent and child link indices,
/// origin, limits.
type RawJoint = (
    String,
    JointKind,
    usize,
    usize,
    Isometry3<f64>,
    Option<JointLimits>,
);

/// The root (the one link no joint has as its child) and the joints in an order that places
/// every parent first, otherwise keeping file order; or what is wrong with the tree.
fn parents_first(
    links: &[Link],
    raw: &[RawJoint],
) -> std::result::Result<(usize, Vec<usize>), String> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| links[l].parent_joint.is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err("every link is some joint's child: the joints form a cycle".into());
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&l| links[l].name.as_str()).collect();
            return Err(format!(
                "links {names:?} have no parent joint; expected exactly one root"
            ));
        }
    };
    // Order joints parents first, otherwise keeping file order (so node order follows the file).
    let mut placed = vec![false; links.len()];
    placed[root] = true;
    let mut order = Vec::with_capacity(raw.len());
    let mut done = vec![false; raw.len()];
    loop {
        let before = order.len();
        for (j, r) in raw.iter().enumerate() {
            if !done[j] && placed[r.2] {
                done[j] = true;
                placed[r.3] = true;
                order.push(j);
            }
        }
        if order.len() == before {
            break;
        }
    }
    if order.len() != raw.len() {
        return Err("some joints are not reachable from the root: the joints form a cycle".into());
    }
    Ok((root, order))
}
