//! Two serial arms matched along their chains (the teleoperation pair: a Panda leads, a UR10e
//! follows): each arm a chain from base to tool, aligned by arc fraction with slack; the end
//! bodies (a hand, a gripper) aligned apart.

use crate::chain_align::{Anchors, Chain, Interior, align};
use crate::graph::EmbodimentGraph;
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
        match t.children[i].as_slice() {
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
/// rest (a joint with no counterpart, such as the Panda's seventh, stays unmatched; fingers that
/// branch past the tool are never matched). The end, from the first fixed node on (a hand, a
/// gripper's housing and a jaw behind it), is aligned with the other's end by its own arc
/// fraction, and against an arm that ends in a flange joint it stays unmatched: a hand is not a
/// wrist joint. Pose-independent: the fractions are the same at every configuration.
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
    let (ae, te) = split_end(expert, &ce);
    let (al, tl) = split_end(learner, &cl);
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
    if !te.is_empty() && !tl.is_empty() {
        aligned.extend(align(
            &arc_fractions(expert, te),
            &arc_fractions(learner, tl),
            cfg.arm_chain_slack,
            interior,
            Anchors::None,
        ));
    }
    Ok(pairs_and_confidence(aligned, ce.len().min(cl.len())))
}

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

/// An arm's chain cut before its first fixed node past the base: the arm's joints, and the end
/// body with whatever hangs on it.
fn split_end<'a>(g: &EmbodimentGraph, chain: &'a [usize]) -> (&'a [usize], &'a [usize]) {
    let cut = (1..chain.len())
        .find(|&k| g.topology.fixed[chain[k]])
        .unwrap_or(chain.len());
    // A chain of fixed nodes only keeps its last as the tool.
    chain.split_at(cut.max(2).min(chain.len()))
}
