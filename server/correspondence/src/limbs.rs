//! Humanoid correspondence by body plan: a graph is cut into limb chains (spine, legs, arms,
//! head) by geometry and tree structure alone, both bodies are brought to one canonical pose,
//! and each chain is aligned with its counterpart by an order-preserving alignment with slack.
//!
//! Why not the paper's QAP on rest poses: its node affinity compares world positions, so it is
//! only as good as the two rest poses agree (arms down vs T-pose, bent elbows, hips at root
//! height), and with non-negative affinities it always matches min(n1, n2) nodes, so a node with
//! no counterpart (a person's wrist on H1, whose arm ends at the elbow) is forced onto something.
//! Here a node stays unmatched when nothing on the other side is within the chain's slack.
//! Nothing reads a joint or link name; ties are broken by geometry, so the result does not
//! depend on node order. `docs/correspondence.md` gives the rules and the measured scores.
//!
//! Conventions: z up (what the loaders produce). Forward and left are the body's own, read off
//! its graph (`body_frame`): a description turned about the vertical matches the same way.

use nalgebra::{Rotation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::body_frame::{self, BodyFrame};
use crate::chain_align::{Anchors, Chain, Interior, align};
use crate::graph::EmbodimentGraph;
use crate::hands::{hand_start, match_fingers};
use crate::tree::Tree;

pub use crate::serial_arms::{arm_chain, match_arm_on_body, match_arms};

/// Slack and canonical-pose settings of the body-plan matcher.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimbConfig {
    /// Slack of the leg chains (feature units: fractions of the leg's drop). Default 0.12.
    pub leg_slack: f64,
    /// Slack of the arm chains (fractions of the arm's reach). Default 0.20.
    pub arm_slack: f64,
    /// Slack of the spine (fractions of the pelvis-to-shoulder arc; above 1, interior spine
    /// nodes pair up in order, up to the shorter spine). Default 1.5.
    pub spine_slack: f64,
    /// Slack of the head chain (height above the shoulders over the body scale). Default 0.20.
    pub head_slack: f64,
    /// Slack of serial arms (fractions of the arm's arc length from base to tool). Default 0.20.
    pub arm_chain_slack: f64,
    /// Nodes left over on both chains between two pairs (a compound joint spread along its bone
    /// on one body) pair in order when closer than this many slacks. Default 3.0; 1 turns it off.
    pub interior_slacks: f64,
    /// Such a pair's gain at distance 0 as a fraction of a pair's within the slack, falling to 0
    /// at `interior_slacks` (0: they only fill what the other pairs leave). Default 1.0.
    pub interior_weight: f64,
    /// The same for serial arms, whose left-over joints are distinct joints (a wrist against an
    /// elbow) rather than one joint's spread axes. Default 0.0.
    pub arm_chain_interior_weight: f64,
}

impl Default for LimbConfig {
    fn default() -> Self {
        Self {
            leg_slack: 0.12,
            arm_slack: 0.20,
            spine_slack: 1.5,
            head_slack: 0.20,
            arm_chain_slack: 0.20,
            interior_slacks: 3.0,
            interior_weight: 1.0,
            arm_chain_interior_weight: 0.0,
        }
    }
}

/// Leg bones longer than this fraction of the leg's arc length are turned straight down (the
/// foot keeps its angle to the shin).
const LONG_LEG_BONE: f64 = 0.2;
/// Arm bones shorter than this fraction of the body scale keep their direction.
const ARM_BONE_MIN: f64 = 0.03;
/// Arm bones within this angle of straight up (collar bones, raised shoulders) keep theirs.
const ARM_UP_CONE_DEG: f64 = 45.0;
/// An arm whose reach is below this fraction of the leg drop is truncated (H1 ends at the
/// elbow): its tip is placed where a complete arm has its elbow.
const ARM_COMPLETE: f64 = 0.48;
/// Where the elbow sits along a complete arm's reach.
const ELBOW_FRACTION: f64 = 0.5;
/// The shoulder is the first arm node at least this far (body scales) out from the hub at rest;
/// nodes before it (collar bones) measure as the shoulder.
const SHOULDER_OFFSET: f64 = 0.10;
/// Hands hang at least this fraction of the pelvis height above the feet (people with arms
/// down: about 0.8); lower, the limbs are front legs (a quadruped).
const HAND_ABOVE_FEET: f64 = 0.25;
pub(crate) const EPS: f64 = 1e-9;

/// Why a graph is not cut into limbs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NotAHumanoid(pub String);

/// The chains of one humanoid graph, node indices from the hub outward.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPlan {
    /// Pelvis hub: where the legs meet.
    pub pelvis: usize,
    /// Shoulder hub: where the arms meet.
    pub shoulders: usize,
    /// Pelvis to shoulder hub, both included.
    pub spine: Vec<usize>,
    /// Left and right legs below the pelvis hub, ending at the foot.
    pub legs: [Vec<usize>; 2],
    /// Left and right arms beyond the shoulder hub, ending at the hand.
    pub arms: [Vec<usize>; 2],
    /// Beyond the shoulder hub, upward, ending at the head (may be empty).
    pub head: Vec<usize>,
}

impl BodyPlan {
    /// Nodes on no chain (sensor frames, fingers, side branches): never matched.
    pub fn off_chain(&self, n: usize) -> Vec<usize> {
        let mut on = vec![false; n];
        for &i in self
            .spine
            .iter()
            .chain(self.legs.iter().flatten())
            .chain(self.arms.iter().flatten())
            .chain(&self.head)
        {
            on[i] = true;
        }
        (0..n).filter(|&i| !on[i]).collect()
    }
}

/// A graph's tree with its positions in the body's own frame (x forward, y left, z up).
fn in_body_frame(g: &EmbodimentGraph) -> (Tree, BodyFrame) {
    let mut t = Tree::new(g);
    let frame = body_frame::estimate(&t);
    t.pos = frame.to_body(&t.pos, t.pos[0]);
    (t, frame)
}

/// Side signs: index 0 is left (+y), 1 is right.
const SIDES: [f64; 2] = [1.0, -1.0];

/// Cuts a humanoid graph into its chains, or says why it is not one.
pub fn body_plan(g: &EmbodimentGraph) -> Result<BodyPlan, NotAHumanoid> {
    plan_of(&in_body_frame(g).0)
}

fn plan_of(t: &Tree) -> Result<BodyPlan, NotAHumanoid> {
    let n = t.pos.len();
    if n < 5 {
        return Err(NotAHumanoid(format!(
            "{n} nodes: a humanoid has at least two legs and two arms"
        )));
    }
    let leaves: Vec<usize> = (1..n).filter(|&i| t.children[i].is_empty()).collect();
    let side_of = |i: usize, hub: usize, s: f64| s * (t.pos[i].y - t.pos[hub].y) > 1e-6;
    // Feet: the lowest leaf on each side of the root.
    let mut feet = [0; 2];
    for (k, &s) in SIDES.iter().enumerate() {
        feet[k] = leaves
            .iter()
            .copied()
            .filter(|&i| side_of(i, 0, s))
            .min_by_key(|&i| t.geometric_key(i))
            .ok_or_else(|| {
                NotAHumanoid(format!(
                    "no leaf on the {} of the root",
                    ["left", "right"][k]
                ))
            })?;
    }
    let pelvis = t.lca(feet[0], feet[1]);
    let legs = feet.map(|f| t.path(pelvis, f)[1..].to_vec());
    let mut in_legs = vec![false; n];
    for leg in &legs {
        for i in t.subtree(leg[0]) {
            in_legs[i] = true;
        }
    }
    // Hands: the leaves farthest from the pelvis along the tree, one on each side.
    let reach = t.geodesic(pelvis);
    let mut hands = [0; 2];
    for (k, &s) in SIDES.iter().enumerate() {
        hands[k] = leaves
            .iter()
            .copied()
            .filter(|&i| !in_legs[i] && side_of(i, pelvis, s))
            .max_by(|&a, &b| {
                let r = |i: usize| (reach[i] * 1e6).round() as i64;
                (r(a), t.geometric_key(a)).cmp(&(r(b), t.geometric_key(b)))
            })
            .ok_or_else(|| {
                NotAHumanoid(format!(
                    "no arm: no leaf outside the legs on the {} of the pelvis",
                    ["left", "right"][k]
                ))
            })?;
    }
    let shoulders = t.lca(hands[0], hands[1]);
    if in_legs[shoulders] {
        return Err(NotAHumanoid("the arms meet inside a leg".into()));
    }
    let foot_z = t.pos[feet[0]].z.max(t.pos[feet[1]].z);
    // H1's arms meet at its torso joint, level with the pelvis: "not below" is enough.
    if !(t.pos[shoulders].z >= t.pos[pelvis].z - 1e-6 && t.pos[pelvis].z > foot_z) {
        return Err(NotAHumanoid(format!(
            "not upright: shoulder hub at z {:.3}, pelvis hub at {:.3}, feet at {:.3} m (expected the shoulders not below the pelvis, the pelvis above the feet)",
            t.pos[shoulders].z, t.pos[pelvis].z, foot_z
        )));
    }
    // A quadruped's front legs are not arms: a hand hangs at most to part of the leg's drop.
    let lowest_hand = t.pos[hands[0]].z.min(t.pos[hands[1]].z);
    if lowest_hand < foot_z + HAND_ABOVE_FEET * (t.pos[pelvis].z - foot_z) {
        return Err(NotAHumanoid(format!(
            "no arms: the leaves taken for hands are at z {:.3} m, as low as the feet ({:.3} m): legs, not arms",
            lowest_hand, foot_z
        )));
    }
    let spine = t.path(pelvis, shoulders);
    let mut arms = hands.map(|h| t.path(shoulders, h)[1..].to_vec());
    // Fingers: past the last arm node that branches (a palm or wrist with several fingers) the
    // chain keeps one node, so one finger's joints do not stand for the hand.
    for arm in &mut arms {
        if let Some(q) = (0..arm.len().saturating_sub(1))
            .rev()
            .find(|&q| t.children[arm[q]].len() >= 2)
        {
            arm.truncate(q + 2);
        }
    }
    if arms.iter().any(|a| a.is_empty()) {
        return Err(NotAHumanoid("a hand is the shoulder hub itself".into()));
    }
    let mut taken = vec![false; n];
    for &i in spine.iter().chain(arms.iter().map(|a| &a[0])) {
        taken[i] = true;
    }
    for arm in &arms {
        for i in t.subtree(arm[0]) {
            taken[i] = true;
        }
    }
    // Head: the highest leaf above the shoulder hub, on a branch of its own.
    let tip = t.children[shoulders]
        .iter()
        .filter(|&&c| !taken[c] && !in_legs[c])
        .flat_map(|&c| t.subtree(c))
        .filter(|&i| t.children[i].is_empty() && t.pos[i].z > t.pos[shoulders].z)
        .max_by_key(|&i| t.geometric_key(i));
    let head = tip.map_or_else(Vec::new, |h| t.path(shoulders, h)[1..].to_vec());
    Ok(BodyPlan {
        pelvis,
        shoulders,
        spine,
        legs,
        arms,
        head,
    })
}

/// Chain features in the canonical pose: spine, left leg, right leg, left arm, right arm, head,
/// left hand, right hand.
fn features(t: &Tree, plan: &BodyPlan) -> [Chain; 8] {
    let mut pos = t.pos.clone();
    let bone = |a: usize, b: usize| (t.pos[b] - t.pos[a]).norm();
    // Canonical pose: long leg bones straight down.
    for leg in &plan.legs {
        let arc: f64 = std::iter::once(plan.pelvis)
            .chain(leg.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| bone(w[0], w[1]))
            .sum();
        repose(t, &mut pos, plan.pelvis, leg, |v| {
            (v.norm() > LONG_LEG_BONE * arc).then(|| -Vector3::z())
        });
    }
    let drop = |pos: &[Vector3<f64>], leg: &[usize], top: f64| {
        top - leg.iter().map(|&i| pos[i].z).fold(f64::INFINITY, f64::min)
    };
    let body_scale = (plan
        .legs
        .iter()
        .map(|l| drop(&pos, l, pos[plan.pelvis].z))
        .sum::<f64>()
        / 2.0)
        .max(EPS);
    let tie_key = |i: usize| (t.pos[i].y - t.pos[plan.pelvis].y).abs() / body_scale;
    // Arms outward, except short bones and bones pointing up.
    for (arm, s) in plan.arms.iter().zip(SIDES) {
        let out = Vector3::new(0.0, s, 0.0);
        repose(t, &mut pos, plan.shoulders, arm, |v| {
            let n = v.norm();
            let up = (v.z / n).clamp(-1.0, 1.0).acos().to_degrees();
            (n >= ARM_BONE_MIN * body_scale && up >= ARM_UP_CONE_DEG).then_some(out)
        });
    }
    // Spine: fraction of the arc from pelvis to shoulder hub.
    let mut arc = vec![0.0];
    for w in plan.spine.windows(2) {
        arc.push(arc.last().unwrap() + bone(w[0], w[1]));
    }
    let total = *arc.last().unwrap();
    let last = (plan.spine.len() - 1).max(1) as f64;
    let spine = plan
        .spine
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let f = if total > EPS {
                arc[k] / total
            } else {
                k as f64 / last
            };
            (i, [f, 0.0, tie_key(i)])
        })
        .collect();
    // Legs: forward offset from the ankle and vertical offset from the leg's first node, over
    // the drop from the first node to the ankle (hip widths differ between bodies, so the
    // lateral offset is left out). The ankle ends the last long bone, so a person's toe past it
    // finds no partner on a robot whose leg ends at the ankle.
    let legs = plan.legs.clone().map(|leg| {
        let top = pos[leg[0]];
        let chain: Vec<usize> = std::iter::once(plan.pelvis)
            .chain(leg.iter().copied())
            .collect();
        let arc: f64 = chain.windows(2).map(|w| bone(w[0], w[1])).sum();
        let ankle = (1..chain.len())
            .rev()
            .find(|&k| bone(chain[k - 1], chain[k]) > LONG_LEG_BONE * arc)
            .map(|k| chain[k]);
        let (ax, d) = match ankle {
            Some(a) => (pos[a].x, (top.z - pos[a].z).max(EPS)),
            None => (top.x, drop(&pos, &leg, top.z).max(EPS)),
        };
        leg.iter()
            .map(|&i| (i, [(pos[i].x - ax) / d, (pos[i].z - top.z) / d, tie_key(i)]))
            .collect()
    });
    let (arms, hands) = arm_features(t, &pos, plan, body_scale, &tie_key);
    // Head: height above the shoulders (the arms' first nodes, at rest) over the body scale;
    // robots whose shoulder hub sits low in the torso (JVRC-1, T1) measure like people.
    let shoulder_z = (t.pos[plan.arms[0][0]].z + t.pos[plan.arms[1][0]].z) / 2.0;
    let head = plan
        .head
        .iter()
        .map(|&i| (i, [(t.pos[i].z - shoulder_z) / body_scale, 0.0, tie_key(i)]))
        .collect();
    let [left_leg, right_leg] = legs;
    let [left_arm, right_arm] = arms;
    let [left_hand, right_hand] = hands;
    [
        spine, left_leg, right_leg, left_arm, right_arm, head, left_hand, right_hand,
    ]
}

/// The arms' and the hands' chain features (see `features`), left then right.
fn arm_features(
    t: &Tree,
    pos: &[Vector3<f64>],
    plan: &BodyPlan,
    body_scale: f64,
    tie_key: &dyn Fn(usize) -> f64,
) -> ([Chain; 2], [Chain; 2]) {
    // Arms: lateral distance beyond the shoulder over the arm's reach from the shoulder (collar
    // nodes before the shoulder measure 0); a truncated arm's tip measures as an elbow. Whether
    // the arms are truncated is decided once for the body, from both arms' mean reach, so two
    // arms near the threshold (a small person) are never measured two ways.
    // Hands apart: an arm is measured to its wrist, and a hand pairs with a hand only.
    let cut: Vec<usize> = plan
        .arms
        .iter()
        .map(|arm| hand_start(t, plan.shoulders, arm).unwrap_or(arm.len()))
        .collect();
    let hands: Vec<Chain> = plan
        .arms
        .iter()
        .zip(&cut)
        .map(|(arm, &c)| {
            arm[c..]
                .iter()
                .map(|&i| (i, [0.0, 0.0, tie_key(i)]))
                .collect()
        })
        .collect();
    let arm_only: Vec<&[usize]> = plan.arms.iter().zip(&cut).map(|(a, &c)| &a[..c]).collect();
    let measured: Vec<(Vec<f64>, f64, f64)> = arm_only
        .iter()
        .zip(SIDES)
        .map(|(arm, s)| {
            let hub = plan.shoulders;
            let lateral: Vec<f64> = arm.iter().map(|&i| s * (pos[i].y - pos[hub].y)).collect();
            let shoulder = arm
                .iter()
                .position(|&i| s * (t.pos[i].y - t.pos[hub].y) >= SHOULDER_OFFSET * body_scale)
                .unwrap_or(0);
            let base = lateral[shoulder];
            let reach = lateral.last().unwrap() - base;
            (lateral, base, reach)
        })
        .collect();
    let truncated = (measured[0].2 + measured[1].2) / 2.0 < ARM_COMPLETE * body_scale;
    let mut arms = [Vec::new(), Vec::new()];
    for (k, (arm, (lateral, base, reach))) in arm_only.iter().zip(&measured).enumerate() {
        let (base, reach) = (*base, *reach);
        let scale = if truncated {
            reach.max(EPS) / ELBOW_FRACTION
        } else {
            reach.max(EPS)
        };
        arms[k] = arm
            .iter()
            .zip(lateral)
            .map(|(&i, l)| (i, [(l.max(base) - base) / scale, 0.0, tie_key(i)]))
            .collect();
    }
    let hands: [Chain; 2] = hands.try_into().expect("two arms");
    (arms, hands)
}

/// Walks a chain from `base`, turning each bone for which `rule` gives a direction onto it; a
/// turned bone carries the rest of the chain with it.
fn repose(
    t: &Tree,
    pos: &mut [Vector3<f64>],
    base: usize,
    chain: &[usize],
    rule: impl Fn(&Vector3<f64>) -> Option<Vector3<f64>>,
) {
    let mut r = Rotation3::identity();
    let mut prev = base;
    for &x in chain {
        let mut v = r * (t.pos[x] - t.pos[prev]);
        if v.norm() > EPS
            && let Some(target) = rule(&v)
        {
            let q = rotation_between(&v, &target);
            r = q * r;
            v = q * v;
        }
        pos[x] = pos[prev] + v;
        prev = x;
    }
}

fn rotation_between(a: &Vector3<f64>, b: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::rotation_between(a, b).unwrap_or_else(|| {
        // Opposite directions: a half turn about any axis normal to `a`.
        let other = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        Rotation3::from_axis_angle(&Unit::new_normalize(a.cross(&other)), std::f64::consts::PI)
    })
}

/// Sorted pairs, and the confidence: the summed margins over the chain nodes of the side with
/// fewer (1 when every node of the smaller body found a partner at feature distance 0).
pub(crate) fn pairs_and_confidence(
    aligned: Vec<(usize, usize, f64)>,
    smaller: usize,
) -> (Vec<(usize, usize)>, f64) {
    let confidence = aligned.iter().map(|p| p.2).sum::<f64>() / smaller.max(1) as f64;
    let mut pairs: Vec<(usize, usize)> = aligned.into_iter().map(|p| (p.0, p.1)).collect();
    pairs.sort_unstable();
    (pairs, confidence.min(1.0))
}

/// What the body-plan matcher found: pairs (expert node, learner node) sorted by expert node,
/// and each side's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct LimbMatch {
    /// Matched pairs.
    pub pairs: Vec<(usize, usize)>,
    /// The expert's chains.
    pub expert: BodyPlan,
    /// The learner's chains.
    pub learner: BodyPlan,
    /// Each side's body frame (how forward was found).
    pub frames: [BodyFrame; 2],
    /// How well the smaller body's chain nodes found partners, in [0, 1]: their summed
    /// alignment margins (1 - feature distance / slack) over their number.
    pub confidence: f64,
}

/// Matches two humanoid graphs chain by chain.
pub fn match_limbs(
    expert: &EmbodimentGraph,
    learner: &EmbodimentGraph,
    cfg: &LimbConfig,
) -> Result<LimbMatch, NotAHumanoid> {
    let which = |side: &str, e: NotAHumanoid| NotAHumanoid(format!("{side}: {}", e.0));
    let ((te, fre), (tl, frl)) = (in_body_frame(expert), in_body_frame(learner));
    let pe = plan_of(&te).map_err(|e| which("expert", e))?;
    let pl = plan_of(&tl).map_err(|e| which("learner", e))?;
    let (fe, fl) = (features(&te, &pe), features(&tl, &pl));
    let slacks = [
        cfg.spine_slack,
        cfg.leg_slack,
        cfg.leg_slack,
        cfg.arm_slack,
        cfg.arm_slack,
        cfg.head_slack,
        cfg.arm_slack,
        cfg.arm_slack,
    ];
    // A pelvis hub that is not the root is a waist joint below a trunk root (T1): if one side
    // is built so and the other is not, the other's pelvis node has no partner on the spine,
    // and only the shoulder ends are anchored.
    let (trunk_e, trunk_l) = (pe.pelvis != 0, pl.pelvis != 0);
    let (mut spine_e, mut spine_l) = (fe[0].clone(), fl[0].clone());
    let mut anchors = Anchors::Ends;
    if trunk_e != trunk_l {
        if trunk_e {
            spine_l.remove(0);
        } else {
            spine_e.remove(0);
        }
        anchors = Anchors::Last;
    }
    let interior = Interior {
        slacks: cfg.interior_slacks,
        weight: cfg.interior_weight,
    };
    let mut aligned = align(&spine_e, &spine_l, cfg.spine_slack, interior, anchors);
    for (k, slack) in slacks.iter().enumerate().skip(1) {
        aligned.extend(align(&fe[k], &fl[k], *slack, interior, Anchors::None));
    }
    match_fingers((&te, &pe), (&tl, &pl), &mut aligned);
    let on_chains = |p: &BodyPlan, n: usize| n - p.off_chain(n).len();
    let smaller = on_chains(&pe, expert.len()).min(on_chains(&pl, learner.len()));
    let (pairs, confidence) = pairs_and_confidence(aligned, smaller);
    Ok(LimbMatch {
        pairs,
        expert: pe,
        learner: pl,
        frames: [fre, frl],
        confidence,
    })
}
