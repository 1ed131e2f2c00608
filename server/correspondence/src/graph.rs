//! Embodiment graphs (Sec. 2.1): nodes are joints (plus the root) with world poses, edges are the
//! physical links between them; d^s is the node degree and d^e the link length.

use std::sync::Arc;

use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::kinematics::{Configuration, ForwardKinematics, JointKind, KinematicModel};

/// Which fixed joints become nodes. Moving joints always do (unless excluded by name).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FixedJointRule {
    /// Every fixed joint is folded into its parent link: no fixed joint is a node.
    FoldAll,
    /// A fixed joint is folded when the body it hangs from (its parent link with everything
    /// folded into it) or its child link is lighter than `min_link_mass`: sensor frames, massless
    /// helper links and a massless placeholder root disappear, a rigid hand with mass stays an
    /// end node, also behind a massless flange frame. Default.
    #[default]
    FoldMassless,
    /// Every fixed joint is a node.
    KeepAll,
}

/// How a kinematic model becomes a graph.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GraphConfig {
    /// Rule for fixed joints. Default `fold_massless`.
    pub fixed_joints: FixedJointRule,
    /// Mass (kg) below which `fold_massless` folds a fixed joint. Default 0.001.
    pub min_link_mass: f64,
    /// Mass (kg) below which `fold_massless` also folds a fixed joint to a leaf link: a frame
    /// with no body of its own (IMU, camera, logo, contact point) that would otherwise become an
    /// end node and absorb a body node. Default 0.01.
    pub min_leaf_mass: f64,
    /// Fraction of the whole description's mass below which `fold_massless` also folds a fixed
    /// joint to a leaf link that hangs beside a moving branch (its parent link carries another
    /// joint that moves or leads to one): a motor rotor, an IMU, a cover or a camera on a limb
    /// or the trunk is an attachment, not a body part, and would otherwise be paired with the
    /// other body's attachments. A chain's end (a foot, a hand, a fingertip) has no such
    /// sibling and stays; a head heavier than this stays. Default 0.01.
    pub min_attachment_fraction: f64,
    /// A leaf lighter than `min_leaf_mass` stays a node when it ends a limb: it is the only
    /// joint on its link, is not a marker (motion capture's End Sites fold) and lies at least
    /// this fraction of the description's size (the diagonal of its link frames' box at zero
    /// configuration) from that link. A massless foot frame at the end of a lower leg
    /// (Solo12's, HyQ's, ANYmal's) is where the leg ends; a contact point a few centimetres
    /// under an ankle is not. Default 0.1.
    pub min_end_fraction: f64,
    /// Fixed joints that are nodes whatever the rule. Default empty.
    pub include: Vec<String>,
    /// Joints (fixed or moving) that are never nodes; their children attach to the nearest kept
    /// ancestor. Default empty.
    pub exclude: Vec<String>,
}

impl Default for GraphConfig {
    fn default() -> Self {
        Self {
            fixed_joints: FixedJointRule::FoldMassless,
            min_link_mass: 1e-3,
            min_leaf_mass: 1e-2,
            min_attachment_fraction: 1e-2,
            min_end_fraction: 0.1,
            include: Vec::new(),
            exclude: Vec::new(),
        }
    }
}

/// The part of a graph that does not change with the configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct GraphTopology {
    /// Node names: the root link's name for the root, the joint's name otherwise.
    pub names: Vec<String>,
    /// Undirected edges `[parent node, child node]`.
    pub edges: Vec<[usize; 2]>,
    /// d^s: the degree of each node.
    pub degrees: Vec<u32>,
    /// The way each node's joint folds, where its description says so: the axis of a revolute
    /// joint whose range lies mostly on one side of zero (a knee, an elbow), signed so that a
    /// positive turn about it goes the long way, in the node's own frame. `None` for other
    /// joints and for descriptions with no limits (motion capture).
    pub folds: Vec<Option<Vector3<f64>>>,
    /// Whether each node's joint is fixed: a rigid body on its parent (a hand, a gripper's
    /// housing, a foot frame), not a joint that moves. `false` for the root and for
    /// descriptions without fixed joints (motion capture).
    pub fixed: Vec<bool>,
    /// Whether each node's joint is a revolute joint with a range, so that `folds` says
    /// something either way: a shoulder's symmetric range says it does not fold, a motion
    /// capture joint's missing range says nothing.
    pub ranged: Vec<bool>,
}

impl GraphTopology {
    /// Builds a topology from names and edges, checking indices and computing degrees.
    pub fn new(names: Vec<String>, edges: Vec<[usize; 2]>) -> Result<Self> {
        let n = names.len();
        let mut degrees = vec![0u32; n];
        for (k, &[i, j]) in edges.iter().enumerate() {
            if i >= n || j >= n || i == j {
                return Err(Error::InvalidTree {
                    origin: "graph".into(),
                    message: format!(
                        "edge {k} = ({i}, {j}) is not between two distinct of the {n} nodes"
                    ),
                });
            }
            degrees[i] += 1;
            degrees[j] += 1;
        }
        Ok(Self {
            folds: vec![None; n],
            fixed: vec![false; n],
            ranged: vec![false; n],
            names,
            edges,
            degrees,
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.names.len()
    }
    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// A geometric graph: topology plus one world pose per node.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbodimentGraph {
    /// Shared, configuration-independent part.
    pub topology: Arc<GraphTopology>,
    /// World pose of each node.
    pub poses: Vec<Isometry3<f64>>,
}

impl EmbodimentGraph {
    /// A graph from a topology and matching poses.
    pub fn new(topology: Arc<GraphTopology>, poses: Vec<Isometry3<f64>>) -> Self {
        assert_eq!(topology.len(), poses.len(), "one pose per node");
        Self { topology, poses }
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.poses.len()
    }
    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }
    /// d^e: the length of each edge at the current poses.
    pub fn edge_lengths(&self) -> impl Iterator<Item = f64> + '_ {
        self.topology.edges.iter().map(|&[i, j]| {
            (self.poses[i].translation.vector - self.poses[j].translation.vector).norm()
        })
    }
}

/// A range whose middle is off zero by at least this fraction of its width folds one way: a
/// knee from -0.1 to 2.9 rad does, a shoulder from -2.9 to 2.9 does not.
const ONE_SIDED: f64 = 0.25;

/// The way a joint folds (see `GraphTopology::folds`).
fn fold(joint: &crate::kinematics::Joint) -> Option<Vector3<f64>> {
    let (JointKind::Revolute { axis }, Some(l)) = (&joint.kind, joint.limits) else {
        return None;
    };
    let (middle, width) = ((l.lower + l.upper) / 2.0, l.upper - l.lower);
    (width > 0.0 && middle.abs() >= ONE_SIDED * width).then(|| axis.into_inner() * middle.signum())
}

/// The diagonal of the box around every link frame at zero configuration: a description's size
/// before any graph exists.
fn frames_diagonal(model: &KinematicModel) -> f64 {
    let mut fk = ForwardKinematics::new(model);
    fk.update(model, &model.zero_configuration());
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for p in &fk.link_poses {
        lo = lo.inf(&p.translation.vector);
        hi = hi.sup(&p.translation.vector);
    }
    (hi - lo).norm()
}

/// A kinematic model together with the graph it induces; produces graphs for configurations.
#[derive(Clone, Debug)]
pub struct Embodiment {
    model: KinematicModel,
    topology: Arc<GraphTopology>,
    /// Link whose frame is each node's pose.
    node_links: Vec<usize>,
}

impl Embodiment {
    /// Builds the graph of `model` under `config`'s folding rule.
    pub fn new(model: KinematicModel, config: &GraphConfig) -> Result<Self> {
        for name in config.exclude.iter().chain(&config.include) {
            model.joint_index(name)?;
        }
        for name in &config.include {
            let j = &model.joints()[model.joint_index(name)?];
            if j.kind != JointKind::Fixed {
                return Err(kinecorr_config::ConfigError::key(
                    "graph.include",
                    format!(
                        "{name:?} is a moving joint; include lists fixed joints (moving joints are always nodes)"
                    ),
                )
                .into());
            }
        }
        let mut child_joints = vec![0usize; model.links().len()];
        for joint in model.joints() {
            child_joints[joint.parent] += 1;
        }
        // Whether a link carries a joint that moves or leads to one that does (joints are
        // listed parents first, so a reverse pass sees every child before its parent).
        let mut moves_below = vec![false; model.links().len()];
        for joint in model.joints().iter().rev() {
            moves_below[joint.parent] |= joint.kind.dof() > 0 || moves_below[joint.child];
        }
        let attachment_mass = config.min_attachment_fraction * model.total_mass();
        let end_length = config.min_end_fraction * frames_diagonal(&model);
        // A fixed joint weighs the body it hangs from (every link folded into the parent's node
        // so far), not the parent link alone: a massless frame between two bodies (a flange
        // between a wrist and a hand) folds away without taking the second body with it.
        let is_node = |j: usize, parent_body: f64| {
            let joint = &model.joints()[j];
            if config.exclude.contains(&joint.name) {
                return false;
            }
            if joint.kind.dof() > 0 || config.include.contains(&joint.name) {
                return true;
            }
            match config.fixed_joints {
                FixedJointRule::FoldAll => false,
                FixedJointRule::KeepAll => true,
                FixedJointRule::FoldMassless => {
                    let child = model.links()[joint.child].mass;
                    let leaf = child_joints[joint.child] == 0;
                    let beside_a_limb = leaf && moves_below[joint.parent];
                    let limb_end = leaf
                        && !model.links()[joint.child].marker
                        && child_joints[joint.parent] == 1
                        && joint.origin.translation.vector.norm() >= end_length;
                    if leaf && child < config.min_leaf_mass {
                        return limb_end;
                    }
                    parent_body.min(child) >= config.min_link_mass
                        && !(beside_a_limb && child < attachment_mass)
                }
            }
        };
        let root = model.root();
        let keep = Self::decide(&model, root, is_node);
        let mut names = vec![model.links()[root].name.clone()];
        let mut node_links = vec![root];
        let mut edges = Vec::new();
        // owner[link] = the node a link's frame hangs from, after folding.
        let mut owner = vec![usize::MAX; model.links().len()];
        owner[root] = 0;
        for (j, joint) in model.joints().iter().enumerate() {
            let parent_node = owner[joint.parent];
            if keep[j] {
                let node = names.len();
                names.push(joint.name.clone());
                node_links.push(joint.child);
                edges.push([parent_node, node]);
                owner[joint.child] = node;
            } else {
                owner[joint.child] = parent_node;
            }
        }
        let mut topology = GraphTopology::new(names, edges)?;
        topology.folds = node_links
            .iter()
            .map(|&l| {
                model.links()[l]
                    .parent_joint
                    .and_then(|j| fold(&model.joints()[j]))
            })
            .collect();
        topology.ranged = node_links
            .iter()
            .map(|&l| {
                model.links()[l].parent_joint.is_some_and(|j| {
                    let joint = &model.joints()[j];
                    matches!(joint.kind, JointKind::Revolute { .. }) && joint.limits.is_some()
                })
            })
            .collect();
        topology.fixed = node_links
            .iter()
            .map(|&l| {
                model.links()[l]
                    .parent_joint
                    .is_some_and(|j| model.joints()[j].kind == JointKind::Fixed)
            })
            .collect();
        let topology = Arc::new(topology);
        Ok(Self {
            model,
            topology,
            node_links,
        })
    }

    /// Which joints are nodes. A fixed joint's rule weighs the body it hangs from as folded so
    /// far, so the joints are visited in an order of the tree's own (depth first; a link's child
    /// joints by the mass they carry, heaviest first, then by where they sit), not in the file's:
    /// a description whose elements are shuffled folds the same frames (ANYmal's massless root
    /// folded its IMU frame or its inertia frame depending on which the file listed first).
    fn decide(
        model: &KinematicModel,
        root: usize,
        is_node: impl Fn(usize, f64) -> bool,
    ) -> Vec<bool> {
        let (joints, links) = (model.joints(), model.links());
        let mut below = vec![Vec::new(); links.len()];
        for (j, joint) in joints.iter().enumerate() {
            below[joint.parent].push(j);
        }
        // Mass carried by each link: its own and everything below it.
        let mut carried: Vec<f64> = links.iter().map(|l| l.mass).collect();
        for joint in joints.iter().rev() {
            carried[joint.parent] += carried[joint.child];
        }
        let key = |j: usize| {
            let t = joints[j].origin.translation.vector;
            let r = |v: f64| (v * 1e6).round() as i64;
            (
                std::cmp::Reverse(r(carried[joints[j].child])),
                [r(t.x), r(t.y), r(t.z)],
            )
        };
        for b in &mut below {
            b.sort_by_key(|&j| key(j));
        }
        let mut keep = vec![false; joints.len()];
        // The body mass of each link's node so far, indexed by the link that starts the node.
        let mut body = vec![0.0; links.len()];
        let mut owner = vec![usize::MAX; links.len()];
        owner[root] = root;
        body[root] = links[root].mass;
        let mut stack: Vec<usize> = below[root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            let joint = &joints[j];
            let start = owner[joint.parent];
            keep[j] = is_node(j, body[start]);
            if keep[j] {
                owner[joint.child] = joint.child;
                body[joint.child] = links[joint.child].mass;
            } else {
                owner[joint.child] = start;
                body[start] += links[joint.child].mass;
            }
            stack.extend(below[joint.child].iter().rev());
        }
        keep
    }

    /// The kinematic model.
    pub fn model(&self) -> &KinematicModel {
        &self.model
    }
    /// The graph's topology.
    pub fn topology(&self) -> &Arc<GraphTopology> {
        &self.topology
    }
    /// The link whose frame gives each node's pose.
    pub fn node_links(&self) -> &[usize] {
        &self.node_links
    }

    /// Writes node poses from an up-to-date forward kinematics into `out` (no allocation once sized).
    pub fn node_poses(&self, fk: &ForwardKinematics, out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        out.extend(self.node_links.iter().map(|&l| fk.link_poses[l]));
    }

    /// The graph at configuration `config`.
    pub fn graph(&self, config: &Configuration) -> Result<EmbodimentGraph> {
        self.model.check_configuration(config)?;
        let mut fk = ForwardKinematics::new(&self.model);
        fk.update(&self.model, config);
        let mut poses = Vec::with_capacity(self.node_links.len());
        self.node_poses(&fk, &mut poses);
        Ok(EmbodimentGraph::new(self.topology.clone(), poses))
    }
}
