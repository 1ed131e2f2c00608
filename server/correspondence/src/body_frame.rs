//! The body's own frame, estimated from its graph at rest, so that matching assumes no axis
//! convention beyond up (gravity, +z as the loaders produce it).
//!
//! Left-right: a bilateral body has mirror limbs, two sibling subtrees of the same shape and
//! length at the same height; the line through each pair (its first nodes that stand apart:
//! hips, shoulders) is the body's lateral axis, and forward is normal to it in the horizontal
//! plane. Which way is forward: the graph's
//! own cues, summed along that normal: toes ahead of the ankle (the end of a hanging limb past
//! its last long bone), knees ahead of the hip-ankle line (knees bend back), a biped's knee
//! joints whose ranges fold the shin back (a robot standing straight-legged on its ankles), a
//! head ahead of the neck. With no mirror pair, or cues too weak to tell, the description's own x
//! axis is taken (its root's x, horizontal: the URDF convention; a mocap clip's root as its frame
//! turns it) and the frame says so, so a caller can put it in its notes.

use nalgebra::{Rotation3, Vector3};

use crate::graph::EmbodimentGraph;
use crate::tree::{Children, Tree};

/// How the forward direction was decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Forward {
    /// From the graph: mirror limbs gave the lateral axis and cues gave the sign.
    FromGraph,
    /// Mirror limbs gave the lateral axis; no cue told front from back: the sign is the one
    /// closest to the description's +x.
    SignFromConvention,
    /// No mirror limbs: the description's own axes (x forward, y left).
    Convention,
}

/// A body frame: `rotation` maps body coordinates (x forward, y left, z up) to the world's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFrame {
    /// Body axes (columns: forward, left, up) in world coordinates.
    pub rotation: Rotation3<f64>,
    /// How forward was decided.
    pub forward: Forward,
}

impl BodyFrame {
    /// Positions in the body frame, relative to `origin` and rounded to a nanometre, so that
    /// a turned copy of a body gives the same numbers to the last bit (ties between co-located
    /// joints then break the same way).
    pub fn to_body(&self, pos: &[Vector3<f64>], origin: Vector3<f64>) -> Vec<Vector3<f64>> {
        let inv = self.rotation.inverse();
        let round = |v: f64| (v * 1e9).round() / 1e9;
        pos.iter()
            .map(|p| (inv * (p - origin)).map(round))
            .collect()
    }

    /// A sentence for a person when the frame was not fully read off the graph.
    pub fn note(&self) -> Option<&'static str> {
        match self.forward {
            Forward::FromGraph => None,
            Forward::SignFromConvention => Some(
                "forward: mirror limbs give the lateral axis but nothing in the rest pose tells front from back (no toes ahead of the ankles, straight knees, no face): the side of the description's +x is taken as front",
            ),
            Forward::Convention => Some(
                "forward: no mirror limbs to estimate a lateral axis from: the description's own x axis is taken as forward (the URDF convention)",
            ),
        }
    }
}

/// Cues weaker than this fraction of the body's size (its mean edge length times the tree
/// depth, a scale that needs no body plan) do not decide the forward sign.
const CUE_MIN: f64 = 0.03;
/// A leg's toe or knee offset below this fraction of its drop is design, not a cue.
const LIMB_CUE_MIN: f64 = 0.06;
/// Mirror subtrees differ by less than this fraction in total length and in height.
const MIRROR_TOLERANCE: f64 = 0.15;
const EPS: f64 = 1e-9;

/// The body frame of a graph at rest, as the matchers estimate it (for pictures and reports).
pub fn of_graph(g: &EmbodimentGraph) -> BodyFrame {
    estimate(&Tree::new(g))
}

/// Estimates the body frame of a graph's tree at rest.
pub(crate) fn estimate(t: &Tree) -> BodyFrame {
    let (children, pos) = (&t.children, &t.pos);
    let n = pos.len();
    let sub = Subtrees::of(t);
    let (scatter, pairs) = mirror_pairs(t, &sub);
    if pairs.is_empty() {
        let h = t.heading;
        return BodyFrame {
            rotation: Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[
                h,
                Vector3::z().cross(&h),
                Vector3::z(),
            ])),
            forward: Forward::Convention,
        };
    }
    let eig = scatter.symmetric_eigen();
    let k = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
        0
    } else {
        1
    };
    let lateral = Vector3::new(eig.eigenvectors[(0, k)], eig.eigenvectors[(1, k)], 0.0).normalize();
    // Forward candidate: normal to the lateral axis; its sign from the cues.
    let mut forward = lateral.cross(&Vector3::z()).normalize();
    let depth = {
        let mut d = vec![0usize; n];
        for i in 0..n {
            for &c in &children[i] {
                d[c] = d[i] + 1;
            }
        }
        d.iter().copied().max().unwrap_or(0).max(1)
    };
    let mean_edge = (1..n).map(|i| edge(t, i)).sum::<f64>() / (n.max(2) - 1) as f64;
    let size = (mean_edge * depth as f64).max(EPS);
    // Legs: the mirror pairs that reach the lowest point (arms hanging at rest bend their
    // elbows either way, so only what stands on the ground is read).
    let floor = pos.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let legs: Vec<_> = pairs
        .iter()
        .filter(|&&(_, c1, c2)| sub.lowest[c1].min(sub.lowest[c2]) <= floor + 0.05 * size)
        .collect();
    // A biped's knees fold back, so the way its knee joints' ranges fold tells front from back
    // on a robot that stands with straight knees and ends at the ankle. Four legs fold every
    // way (a dog's hind knees back, ANYmal's in an X): there the ranges are not read.
    let biped = legs.len() == 1;
    let cue: f64 = legs
        .iter()
        .flat_map(|&&(_, c1, c2)| [c1, c2])
        .map(|c| limb_cue(t, &sub.lowest, c, &forward, biped))
        .sum::<f64>()
        + head_cue(t, &pairs, &forward);
    let kind = if cue.abs() >= CUE_MIN * size {
        if cue < 0.0 {
            forward = -forward;
        }
        Forward::FromGraph
    } else {
        let (along, aside) = (
            forward.dot(&t.heading),
            forward.dot(&Vector3::z().cross(&t.heading)),
        );
        if along < 0.0 || (along.abs() < EPS && aside < 0.0) {
            forward = -forward;
        }
        Forward::SignFromConvention
    };
    let left = Vector3::z().cross(&forward);

    let rotation = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[
        forward,
        left,
        Vector3::z(),
    ]));
    BodyFrame {
        rotation,
        forward: kind,
    }
}

/// The body's mirror limb pairs (hub, limb, its mirror) and the scatter of their lateral
/// directions (each pair's horizontal difference as a line, weighted by the limb's length).
fn mirror_pairs(t: &Tree, sub: &Subtrees) -> (nalgebra::Matrix2<f64>, Vec<(usize, usize, usize)>) {
    let (children, pos) = (&t.children, &t.pos);
    let shape = shapes(children);
    let length = |i: usize| sub.length[i];
    let centroid = |i: usize| sub.pos_sum[i] / sub.count[i] as f64;
    // Mirror pairs: the lateral axis is the length-weighted mean of their horizontal
    // differences, taken as a line (outer products), so no pair's order or sign matters.
    let mut scatter = nalgebra::Matrix2::<f64>::zeros();
    let mut pairs = Vec::new();
    // A limb's links (its subtree's and the one to its hub), sorted: mirror limbs have the
    // same ones.
    let links = |c: usize| {
        let mut v: Vec<f64> = t.subtree(c).iter().map(|&x| edge(t, x)).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    for (b, cs) in children.iter().enumerate() {
        // Among several limbs of one shape at a hub (a quadruped's four legs, a hand's
        // fingers), only mutually nearest ones are mirror pairs: front left with front right,
        // not front left with hind left.
        let nearest = |c: usize| {
            cs.iter()
                .copied()
                .filter(|&o| o != c && shape[o] == shape[c])
                .min_by(|&a, &o| {
                    (pos[a] - pos[c])
                        .norm()
                        .total_cmp(&(pos[o] - pos[c]).norm())
                })
        };
        for (k, &c1) in cs.iter().enumerate() {
            // A limb has at least two links (below): a leaf is no limb.
            if children[c1].is_empty() {
                continue;
            }
            for &c2 in &cs[k + 1..] {
                if shape[c1] != shape[c2] || nearest(c1) != Some(c2) || nearest(c2) != Some(c1) {
                    continue;
                }
                let (l1, l2) = (length(c1) + edge(t, c1), length(c2) + edge(t, c2));
                let l = l1.max(l2);
                if l < EPS || (l1 - l2).abs() > MIRROR_TOLERANCE * l {
                    continue;
                }
                // A limb has at least two links, each matching its mirror's (offsets under a
                // twentieth of the limb are noise): two frames or two random branches of
                // similar total length are no evidence of a body's symmetry.
                let (k1, k2) = (links(c1), links(c2));
                let same = k1.iter().zip(&k2).all(|(a, b)| {
                    (a - b).abs() <= MIRROR_TOLERANCE * a.max(*b) || a.max(*b) < 0.05 * l
                });
                if k1.len() < 2 || !same {
                    continue;
                }
                // The first nodes of the two limbs that stand apart (hips, shoulders): they
                // hang where the body puts them, whatever pose the limbs are in (a walk's
                // first frame has one leg ahead). Down single chains only; past a branch,
                // the limbs' centroids.
                let (mut u, mut v) = (c1, c2);
                let mut d = pos[u] - pos[v];
                while d.xy().norm() < 0.05 * l && children[u].len() == 1 && children[v].len() == 1 {
                    (u, v) = (children[u][0], children[v][0]);
                    d = pos[u] - pos[v];
                }
                if d.xy().norm() < 0.05 * l {
                    d = centroid(c1) - centroid(c2);
                }
                let h = Vector3::new(d.x, d.y, 0.0);
                if h.norm() < 0.05 * l || d.z.abs() > MIRROR_TOLERANCE * l {
                    continue;
                }
                let u = h.normalize();
                scatter += l * nalgebra::Matrix2::new(u.x * u.x, u.x * u.y, u.x * u.y, u.y * u.y);
                pairs.push((b, c1, c2));
            }
        }
    }
    (scatter, pairs)
}

/// The forward cue of one mirror limb that hangs down (a leg): its end past the last long
/// drop (toes ahead of the ankle), and its middle ahead of the line from its top to that
/// ankle (a bent knee); with `folds`, also the way its knee's range folds the shin (back).
/// Zero for limbs that do not hang.
fn limb_cue(t: &Tree, lowest: &[f64], top: usize, forward: &Vector3<f64>, folds: bool) -> f64 {
    let pos = &t.pos;
    // The limb's main chain: from its top, always into the child whose subtree reaches lowest.
    let mut chain = vec![top];
    while let Some(&next) = t.children[*chain.last().unwrap()]
        .iter()
        .min_by(|&&a, &&b| lowest[a].total_cmp(&lowest[b]))
    {
        chain.push(next);
    }
    let drop = pos[top].z - pos[*chain.last().unwrap()].z;
    let reach = (pos[*chain.last().unwrap()] - pos[top]).norm().max(EPS);
    if chain.len() < 2 || drop < 0.7 * reach {
        return 0.0;
    }
    // The ankle ends the last bone that drops a fifth of the limb or more.
    let Some(ankle) = (1..chain.len())
        .rev()
        .find(|&k| pos[chain[k - 1]].z - pos[chain[k]].z > 0.2 * drop)
        .map(|k| chain[k])
    else {
        return 0.0;
    };
    let at = |i: usize| pos[i].dot(forward);
    // Everything past the ankle (toes, heel, contact points), by mean.
    let past: Vec<usize> = t
        .subtree(ankle)
        .into_iter()
        .filter(|&x| x != ankle)
        .collect();
    let toes = if past.is_empty() {
        0.0
    } else {
        past.iter().map(|&x| at(x) - at(ankle)).sum::<f64>() / past.len() as f64
    };
    // Knees: the chain's nodes in the middle half of the drop from top to ankle (not the
    // joints of a hip or ankle cluster, whose offsets are design, not pose), ahead of the
    // straight line.
    let ka = chain.iter().position(|&x| x == ankle).unwrap();
    let knees: f64 = chain[1..ka]
        .iter()
        .filter_map(|&x| {
            let f = (pos[top].z - pos[x].z) / (pos[top].z - pos[ankle].z).max(EPS);
            (0.25..=0.75)
                .contains(&f)
                .then(|| at(x) - (at(top) + f * (at(ankle) - at(top))))
        })
        .sum();
    // A knee joint folding its shin (where the ankle goes under a positive turn about the
    // signed axis): the shin swings back, so forward is the other way.
    let fold: f64 = if folds {
        chain[1..ka]
            .iter()
            .filter(|&&x| {
                let f = (pos[top].z - pos[x].z) / (pos[top].z - pos[ankle].z).max(EPS);
                (0.25..=0.75).contains(&f)
            })
            .filter_map(|&x| t.folds[x].map(|a| -a.cross(&(pos[ankle] - pos[x])).dot(forward)))
            .sum()
    } else {
        0.0
    };
    // Offsets of a few centimetres are where a designer put a joint (JVRC-1's knees sit 2 cm
    // behind a straight leg), not a pose: only clear ones count.
    let clear = |v: f64| {
        if v.abs() >= LIMB_CUE_MIN * drop {
            v
        } else {
            0.0
        }
    };
    clear(toes) + clear(knees) + clear(fold)
}

/// The forward cue of a head: the highest leaf of a subtree that is in no mirror pair and
/// rises above the node it hangs from (a face or head ahead of the neck), measured from the
/// node where it starts rising.
fn head_cue(t: &Tree, pairs: &[(usize, usize, usize)], forward: &Vector3<f64>) -> f64 {
    let (children, pos) = (&t.children, &t.pos);
    let mut cue = 0.0;
    for &(b, _, _) in pairs {
        for &c in &children[b] {
            if pairs.iter().any(|p| p.0 == b && (p.1 == c || p.2 == c)) {
                continue;
            }
            let s = t.subtree(c);
            let Some(&tip) = s.iter().max_by(|&&x, &&y| pos[x].z.total_cmp(&pos[y].z)) else {
                continue;
            };
            if pos[tip].z > pos[b].z + EPS && children[tip].is_empty() && t.parent[tip].is_some() {
                cue += (pos[tip] - pos[c]).dot(forward);
            }
        }
    }
    cue
}

/// The length of the link from a node to its parent (0 at the root).
fn edge(t: &Tree, i: usize) -> f64 {
    t.parent[i].map_or(0.0, |p| (t.pos[i] - t.pos[p]).norm())
}

/// What the frame estimate reads of every node's subtree, summed once (leaves first).
struct Subtrees {
    /// The summed lengths of the links to the subtree's nodes (its root's own link included).
    length: Vec<f64>,
    /// The summed positions of its nodes, and how many there are.
    pos_sum: Vec<Vector3<f64>>,
    count: Vec<usize>,
    /// Its lowest height.
    lowest: Vec<f64>,
}

impl Subtrees {
    fn of(t: &Tree) -> Self {
        let n = t.pos.len();
        let mut s = Self {
            length: (0..n).map(|i| edge(t, i)).collect(),
            pos_sum: t.pos.clone(),
            count: vec![1; n],
            lowest: t.pos.iter().map(|p| p.z).collect(),
        };
        for x in t.subtree(0).into_iter().rev() {
            if let Some(p) = t.parent[x] {
                s.length[p] += s.length[x];
                s.pos_sum[p] = s.pos_sum[p] + s.pos_sum[x];
                s.count[p] += s.count[x];
                s.lowest[p] = s.lowest[p].min(s.lowest[x]);
            }
        }
        s
    }
}

/// A canonical id of each rooted subtree's shape (AHU): equal ids, isomorphic subtrees.
fn shapes(children: &Children) -> Vec<usize> {
    let n = children.len();
    let mut order = Vec::with_capacity(n);
    let mut stack = vec![0];
    while let Some(x) = stack.pop() {
        order.push(x);
        stack.extend(&children[x]);
    }
    // Ids: 0 a leaf; one child of shape k: `chain[k]`; several: by their sorted shapes.
    let mut count = 1;
    let mut chain: Vec<Option<usize>> = vec![None; n];
    let mut fans: std::collections::BTreeMap<Vec<usize>, usize> = Default::default();
    let mut shape = vec![0; n];
    for &x in order.iter().rev() {
        shape[x] = match &children[x] {
            [] => 0,
            [c] => *chain[shape[*c]].get_or_insert_with(|| {
                count += 1;
                count - 1
            }),
            many => {
                let mut key: Vec<usize> = many.iter().map(|&c| shape[c]).collect();
                key.sort_unstable();
                *fans.entry(key).or_insert_with(|| {
                    count += 1;
                    count - 1
                })
            }
        };
    }
    shape
}
