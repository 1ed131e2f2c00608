//! Two serial arms matched along their chains (the teleoperation pair: a Panda leads, a UR10e
//! follows): each arm a chain from base to tool, aligned by arc fraction with slack; the end
//! bodies (a hand, a gripper and its fingers) matched apart as trees. An arm against a larger
//! body that carries one (an arm on a legged base) is matched the same way with that body's
//! most arm-like branch (`match_arm_on_body`).

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::{Rotation3, Vector3};

use crate::chain_align::{Anchors, Chain, Interior, align};
use crate::graph::{EmbodimentGraph, GraphTopology};
use crate::limbs::{EPS, LimbConfig, NotAHumanoid, pairs_and_confidence};
use crate::tree::Tree;

/// Branches beyond an arm's tool (gripper fingers) are at most this fraction of the arm's arc.
const END_BRANCH: f64 = 0.15;

/// A serial arm's main chain, base to tool, or why the graph is not one: from the root, each
/// node has one child until the tool, past which only short branches (fingers) hang.
pub fn arm_chain(g: &EmbodimentGraph) -> Result<Vec<usize>, NotAHumanoid> {
    let t = Tree::new(g);
    let mut chain = vec![0];
    let mut arc = 0.0;
    loop {
        let i = *chain.last().unwrap();
        match &t.children[i] {
            [] => return Ok(chain),
            [only] => {
                arc += (t.pos[*only] - t.pos[i]).norm();
                chain.push(*only);
            }
            many => {
                let reach = |c: usize| {
                    let d = t.geodesic(i);
                    t.subtree(c).iter().map(|&x| d[x]).fold(0.0, f64::max)
                };
                let longest = many.iter().map(|&c| reach(c)).fold(0.0, f64::max);
                if longest <= END_BRANCH * arc.max(EPS) {
                    return Ok(chain);
                }
                return Err(NotAHumanoid(format!(
                    "not a serial arm: node {i} branches into {} chains",
                    many.len()
                )));
            }
        }
    }
}

/// Serial arms matched along their chains: each node's feature is its fraction of the arc
/// length from base to its last joint before a rigid end body, base and that joint are pinned
/// to each other, and the order-preserving alignment with slack `cfg.arm_chain_slack` pairs the
/// rest (a joint with no counterpart, such as the Panda's seventh, stays unmatched). What lies
/// below the pinned joints (a hand, a gripper's housing, its jaws or fingers, on the chain or
/// branching past it) is matched as two trees (`match_ends`); against an arm that ends in a
/// flange joint it stays unmatched: a hand is not a wrist joint.
pub fn match_arms(
    expert: &EmbodimentGraph,
    learner: &EmbodimentGraph,
    cfg: &LimbConfig,
) -> Result<(Vec<(usize, usize)>, f64), NotAHumanoid> {
    let which = |side: &str, e: NotAHumanoid| NotAHumanoid(format!("{side}: {}", e.0));
    let ce = arm_chain(expert).map_err(|e| which("expert", e))?;
    let cl = arm_chain(learner).map_err(|e| which("learner", e))?;
    if ce.len() < 2 || cl.len() < 2 {
        return Err(NotAHumanoid("an arm needs a base and a tool".into()));
    }
    let (ae, al) = (arm_joints(expert, &ce), arm_joints(learner, &cl));
    let interior = Interior {
        slacks: cfg.interior_slacks,
        weight: cfg.arm_chain_interior_weight,
    };
    let mut aligned = align(
        &arc_fractions(expert, ae),
        &arc_fractions(learner, al),
        cfg.arm_chain_slack,
        interior,
        Anchors::Ends,
    );
    let (te, tl) = (&ce[ae.len()..], &cl[al.len()..]);
    let (je, jl) = (ae[ae.len() - 1], al[al.len() - 1]);
    match match_ends((expert, je), (learner, jl)) {
        Some(ends) => aligned.extend(ends),
        // An end with no extent (frames at the flange) has no shape to match: the end bodies
        // on the chains pair by their order.
        None if !te.is_empty() && !tl.is_empty() => aligned.extend(align(
            &arc_fractions(expert, te),
            &arc_fractions(learner, tl),
            cfg.arm_chain_slack,
            interior,
            Anchors::None,
        )),
        None => {}
    }
    Ok(pairs_and_confidence(aligned, ce.len().min(cl.len())))
}

/// A serial arm against a body that carries one (an arm on a legged or wheeled base, a
/// person's arm): every branch of the body that is a serial arm by itself (`arm_chain`, with at
/// least `ARM_JOINTS` moving joints), from the last fixed frame above its first moving joint, is
/// matched to the arm along the chains (`match_arms`); the branch with the largest summed
/// margins is kept, and the rest of the body stays unmatched. An error unless exactly one side
/// is a serial arm and the other has an arm-like branch.
pub fn match_arm_on_body(
    expert: &EmbodimentGraph,
    learner: &EmbodimentGraph,
    cfg: &LimbConfig,
) -> Result<ArmOnBody, NotAHumanoid> {
    let arm_is_learner = match (arm_chain(expert).is_ok(), arm_chain(learner).is_ok()) {
        (true, false) => false,
        (false, true) => true,
        _ => {
            return Err(NotAHumanoid(
                "not one serial arm against a body that carries one".into(),
            ));
        }
    };
    let (arm, body) = if arm_is_learner {
        (learner, expert)
    } else {
        (expert, learner)
    };
    let arm_len = arm_chain(arm)?.len();
    // The branch with the largest summed margins (the first of equals, in geometric order).
    let mut best: Option<(f64, ArmOnBody)> = None;
    for (nodes, branch, branch_len) in arm_branches(body) {
        let Ok((pairs, confidence)) = match_arms(arm, &branch, cfg) else {
            continue;
        };
        let summed = confidence * arm_len.min(branch_len) as f64;
        if best.as_ref().is_none_or(|b| summed > b.0) {
            let pairs = pairs.into_iter().map(|(i, j)| (i, nodes[j])).collect();
            let at = nodes[0];
            best = Some((
                summed,
                ArmOnBody {
                    pairs,
                    confidence,
                    at,
                },
            ));
        }
    }
    let (_, mut m) =
        best.ok_or_else(|| NotAHumanoid("the body has no branch that is a serial arm".into()))?;
    if arm_is_learner {
        m.pairs = m.pairs.into_iter().map(|(i, j)| (j, i)).collect();
    }
    m.pairs.sort_unstable();
    Ok(m)
}

/// A serial arm matched against the arm a larger body carries (`match_arm_on_body`).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmOnBody {
    /// Matched pairs (expert node, learner node), sorted by expert node.
    pub pairs: Vec<(usize, usize)>,
    /// The arm chains' summed margins over the shorter chain's node count, in [0, 1].
    pub confidence: f64,
    /// The body's node the matched branch starts at (its arm's base frame).
    pub at: usize,
}

/// A branch needs this many moving joints on its chain to count as an arm (a gripper's finger
/// is a serial chain too).
const ARM_JOINTS: usize = 3;

/// The body's branches that are serial arms, each from the last fixed frame above its first
/// moving joint, as graphs of their own (with each node's index in the body, and the length of
/// the branch's chain), in an order of geometry alone so that ties do not depend on node order.
fn arm_branches(body: &EmbodimentGraph) -> Vec<(Vec<usize>, EmbodimentGraph, usize)> {
    let t = Tree::new(body);
    let fixed = &body.topology.fixed;
    let mut starts: Vec<usize> = (0..body.len())
        .filter(|&i| t.children[i].len() > 1)
        .flat_map(|hub| t.children[hub].to_vec())
        .map(|mut base| {
            while let [only] = t.children[base] {
                if !(fixed[base] && fixed[only]) {
                    break;
                }
                base = only;
            }
            base
        })
        .collect();
    starts.sort_by_key(|&i| t.geometric_key(i));
    starts
        .into_iter()
        .filter_map(|base| {
            let nodes = t.subtree(base);
            let branch = part(body, &nodes);
            let chain = arm_chain(&branch).ok()?;
            let moving = arm_joints(&branch, &chain)
                .iter()
                .filter(|&&i| i != 0 && !branch.topology.fixed[i])
                .count();
            (moving >= ARM_JOINTS).then_some((nodes, branch, chain.len()))
        })
        .collect()
}

/// The graph of `nodes` (a subtree, its root first) with their poses and joint facts.
fn part(g: &EmbodimentGraph, nodes: &[usize]) -> EmbodimentGraph {
    let mut local = vec![usize::MAX; g.len()];
    for (k, &x) in nodes.iter().enumerate() {
        local[x] = k;
    }
    let edges = g
        .topology
        .edges
        .iter()
        .filter(|&&[p, c]| local[p] != usize::MAX && local[c] != usize::MAX)
        .map(|&[p, c]| [local[p], local[c]])
        .collect();
    let top = &g.topology;
    let names = nodes.iter().map(|&x| top.names[x].clone()).collect();
    let mut topology = GraphTopology::new(names, edges).expect("a subtree is a tree");
    topology.folds = nodes.iter().map(|&x| top.folds[x]).collect();
    topology.fixed = nodes.iter().map(|&x| top.fixed[x]).collect();
    topology.ranged = nodes.iter().map(|&x| top.ranged[x]).collect();
    let poses = nodes.iter().map(|&x| g.poses[x]).collect();
    EmbodimentGraph::new(Arc::new(topology), poses)
}

/// The ends of two arms below their pinned last joints `je` and `jl` (a hand, a gripper's
/// housing, its jaws or fingers, whether on the chain or branching past it), matched as trees
/// (`tree_match`), each turned so that it points up from its joint (towards the mean of its
/// nodes): a Panda's two fingers past its hand then pair with a Kinova's two fingers past its
/// last joint. Margin 0 each in the confidence. None when either end reaches no farther than
/// `END_EXTENT` of its arm's arc from its joint (a tool frame at the flange: no shape to
/// match), or has nothing below its joint.
fn match_ends(
    (ge, je): (&EmbodimentGraph, usize),
    (gl, jl): (&EmbodimentGraph, usize),
) -> Option<Vec<(usize, usize, f64)>> {
    let upright = |g: &EmbodimentGraph, j: usize| {
        let t = Tree::new(g);
        let nodes = t.subtree(j);
        let arc: f64 = t
            .to_root(j)
            .windows(2)
            .map(|w| (t.pos[w[0]] - t.pos[w[1]]).norm())
            .sum();
        let far = nodes
            .iter()
            .map(|&x| (t.pos[x] - t.pos[j]).norm())
            .fold(0.0, f64::max);
        if nodes.len() < 2 || far <= END_EXTENT * arc.max(EPS) {
            return None;
        }
        let mean = nodes
            .iter()
            .map(|&x| t.pos[x] - t.pos[j])
            .sum::<Vector3<f64>>()
            / nodes.len() as f64;
        let turn = Rotation3::rotation_between(&mean, &Vector3::z())
            .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), PI));
        Some(t.subgraph(j, &turn))
    };
    let (ne, he) = upright(ge, je)?;
    let (nl, hl) = upright(gl, jl)?;
    let pairs = crate::tree_match::match_in_place(&he, &hl);
    Some(
        pairs
            .into_iter()
            .filter(|&(i, j)| i != 0 && j != 0)
            .map(|(i, j)| (ne[i], nl[j], 0.0))
            .collect(),
    )
}

/// An arm's end reaching no farther than this fraction of the arm's arc from its last joint has
/// no shape of its own (`match_ends`).
const END_EXTENT: f64 = 0.01;

/// A chain's nodes with their fractions of its arc length (a single node: 0).
fn arc_fractions(g: &EmbodimentGraph, chain: &[usize]) -> Chain {
    let mut arc = vec![0.0];
    for w in chain.windows(2) {
        let d = (g.poses[w[1]].translation.vector - g.poses[w[0]].translation.vector).norm();
        arc.push(arc.last().unwrap() + d);
    }
    let total = arc.last().copied().unwrap_or(0.0).max(EPS);
    chain
        .iter()
        .zip(&arc)
        .map(|(&i, a)| (i, [a / total, 0.0, 0.0]))
        .collect()
}

/// An arm's chain up to its last joint before its first fixed node past the base (the end body
/// and whatever hangs on it are matched apart, `match_ends`).
fn arm_joints<'a>(g: &EmbodimentGraph, chain: &'a [usize]) -> &'a [usize] {
    let cut = (1..chain.len())
        .find(|&k| g.topology.fixed[chain[k]])
        .unwrap_or(chain.len());
    // A chain of fixed nodes only keeps its last as the tool.
    &chain[..cut.max(2).min(chain.len())]
}
