//! Hands within the body plan (`limbs`): where an arm's hand begins, so that an arm is measured
//! to its wrist and a hand pairs with a hand only, and the fingers of two hands matched as trees.

use nalgebra::{Rotation3, Vector3};

use crate::graph::EmbodimentGraph;
use crate::limbs::BodyPlan;
use crate::tree::Tree;

/// Where an arm's hand begins, if it has one: its last node when it stands for fingers past a
/// branching wrist (the plan keeps one), or when it is a rigid body on a short last bone (under
/// `HAND_BONE` of the arm's arc: a person's hand, G1's palm; DeepMimic's fixed wrist ends its
/// forearm and is the wrist). An arm without one (T1's ends in a wrist roll, H1's at its elbow)
/// has nothing for a hand to pair with.
pub(crate) fn hand_start(t: &Tree, hub: usize, arm: &[usize]) -> Option<usize> {
    let k = arm.len().checked_sub(1).filter(|&k| k > 0)?;
    let bone = |a: usize, b: usize| (t.pos[b] - t.pos[a]).norm();
    let arc: f64 = std::iter::once(hub)
        .chain(arm.iter().copied())
        .collect::<Vec<_>>()
        .windows(2)
        .map(|w| bone(w[0], w[1]))
        .sum();
    let past_fan = t.children[arm[k - 1]].len() >= 2;
    let short_body = t.fixed[arm[k]] && bone(arm[k - 1], arm[k]) < HAND_BONE * arc;
    (past_fan || short_body).then_some(k)
}

/// A rigid last body on a bone shorter than this fraction of its arm's arc is a hand.
const HAND_BONE: f64 = 0.25;

/// An arm's wrist, where its hand branches into fingers (the plan keeps one finger's first node
/// on the chain); None for an arm that ends otherwise.
fn fingered_wrist(t: &Tree, arm: &[usize]) -> Option<usize> {
    let k = arm.len().checked_sub(2)?;
    (t.children[arm[k]].len() >= 2).then_some(arm[k])
}

/// Fingers: where both arms of one side branch into fingers past wrists that are paired with
/// each other, the two hands (each wrist's subtree) are matched as trees (`tree_match`), each
/// hand turned about the body's forward axis so that its forearm points up: a person's hand
/// hanging at the side and a robot's held out in a T-pose then face one way, thumbs forward on
/// both. Those pairs replace the one pair the chains made inside the hands (a finger node for
/// the hand); each counts with margin 0 in the confidence, which is over chain nodes.
pub(crate) fn match_fingers(
    (te, pe): (&Tree, &BodyPlan),
    (tl, pl): (&Tree, &BodyPlan),
    aligned: &mut Vec<(usize, usize, f64)>,
) {
    for k in 0..2 {
        let (Some(we), Some(wl)) = (
            fingered_wrist(te, &pe.arms[k]),
            fingered_wrist(tl, &pl.arms[k]),
        ) else {
            continue;
        };
        if !aligned.iter().any(|p| p.0 == we && p.1 == wl) {
            continue;
        }
        let (he, ge) = hand_graph(te, pe, we);
        let (hl, gl) = hand_graph(tl, pl, wl);
        aligned.retain(|p| !(he[1..].contains(&p.0) || hl[1..].contains(&p.1)));
        for (i, j) in crate::tree_match::match_in_place(&ge, &gl) {
            if i != 0 && j != 0 {
                aligned.push((he[i], hl[j], 0.0));
            }
        }
    }
}

/// The hand beyond wrist `w`: its nodes (the wrist first) and their graph, placed at the wrist
/// and turned about the forward axis so that the forearm points up.
fn hand_graph(t: &Tree, plan: &BodyPlan, w: usize) -> (Vec<usize>, EmbodimentGraph) {
    let elbow = t.parent[w].unwrap_or(plan.shoulders);
    let p = t.pos[w] - t.pos[elbow];
    t.subgraph(
        w,
        &Rotation3::from_axis_angle(&Vector3::x_axis(), p.y.atan2(p.z)),
    )
}
