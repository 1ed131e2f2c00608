//! One body prepared for the tree matcher (`tree_match`): positions in its own frame over its
//! size, each branch's direction from its hub and reach (a gripper's jaws and a hand's short
//! rigid end not lengthening its limb), and each branch's nodes sorted by their place along it,
//! so that the dynamic programme's innermost loop reads one array.

use nalgebra::Vector3;

use crate::body_frame::{self, BodyFrame};
use crate::graph::EmbodimentGraph;
use crate::tree::{Children, Tree};

/// Added to every branch's reach (body sizes) before reaches are compared
/// (`TreeConfig::reach_weight`), so that short branches are not told apart by millimetres.
const REACH_FLOOR: f64 = 0.1;
/// A branch whose centre of length lies closer to its hub than this (body sizes) has no direction.
const APART: f64 = 0.02;

/// One body prepared for matching: positions in its own frame over its size, and each branch's
/// nodes with their places along it.
pub(crate) struct Body {
    pub(crate) tree: Tree,
    pub(crate) pos: Vec<Vector3<f64>>,
    /// For each node: the direction from its parent to its branch's centre of length, a unit
    /// vector in the body frame (zero when that centre is at the parent).
    pub(crate) dir: Vec<Vector3<f64>>,
    /// For each node: the natural log of its branch's reach (`limb_reach`) in body sizes plus
    /// `REACH_FLOOR`, for `TreeConfig::reach_weight`.
    pub(crate) log_reach: Vec<f64>,
    pub(crate) depth: Vec<usize>,
    /// The deepest node's depth.
    pub(crate) deepest: f64,
    /// Each node's subtree size (itself included).
    pub(crate) size: Vec<usize>,
    /// For each node `c`: every node of its branch (`c` and below), sorted by place
    /// (`Body::branch`).
    pub(crate) branch: Vec<Place>,
    /// Where each node's branch lies in `branch`: `branch_at[c]..branch_at[c + 1]`.
    pub(crate) branch_at: Vec<usize>,
    /// Children sorted by geometry, so assignments do not depend on node order.
    pub(crate) children: Children,
    /// Nodes in postorder (children before parents).
    pub(crate) post: Vec<usize>,
    /// The nodes with children, in postorder: the only ones a pair below can be made under.
    pub(crate) inner: Vec<usize>,
}

/// A node of a branch as the dynamic programme reads it, in one place so that its innermost
/// loop touches one array.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Place {
    pub(crate) node: usize,
    /// The arc from the branch's hub to the node over the branch's reach.
    pub(crate) at: f64,
    /// The node's depth in its tree (tie-breaks).
    pub(crate) depth: f64,
    /// Its joint's kind by its range: 0 no range, 1 a range that does not fold one way, 2 one
    /// that does (so a product of 2 is a folding joint against a roll).
    pub(crate) kind: u8,
    /// 0 a moving joint, 1 a fixed end (nothing below), 2 a fixed frame with something below.
    pub(crate) rigid: u8,
    /// How much of the node's own link counts towards the branch's reach (`limb_reach`): 1
    /// along the limb, less past a fan (a gripper's jaws), 0 inside a hand. Nodes past their
    /// limb's end all lie near its end along it; this tells them from the limb's last joints.
    pub(crate) counted: f64,
}

impl Body {
    pub(crate) fn new(g: &EmbodimentGraph) -> (Self, BodyFrame) {
        let tree = Tree::new(g);
        let frame = body_frame::estimate(&tree);
        (Self::of_tree(tree, g, &frame), frame)
    }

    /// The body with its positions in `frame` (relative to its root).
    pub(crate) fn in_frame(g: &EmbodimentGraph, frame: &BodyFrame) -> Self {
        Self::of_tree(Tree::new(g), g, frame)
    }

    /// `in_frame` for the tree of `g`, already built.
    fn of_tree(mut tree: Tree, g: &EmbodimentGraph, frame: &BodyFrame) -> Self {
        let kind = |i: usize| match (g.topology.ranged[i], g.topology.folds[i].is_some()) {
            (false, _) => 0u8,
            (true, false) => 1,
            (true, true) => 2,
        };
        tree.pos = frame.to_body(&tree.pos, tree.pos[0]);
        let n = tree.pos.len();
        // Size: half the tree's diameter (two sweeps of geodesics), whatever the root.
        let d0 = tree.geodesic(0);
        let far = argmax(&d0);
        let diameter = tree.geodesic(far).iter().copied().fold(0.0, f64::max);
        let size = (diameter / 2.0).max(1e-9);
        let pos: Vec<Vector3<f64>> = tree.pos.iter().map(|p| p / size).collect();
        let arc: Vec<f64> = d0.iter().map(|d| d / size).collect();
        // Children by geometry (then subtree size), and every walk in that order, so that ties
        // break the same way whatever the node order.
        let sizes = subtree_sizes(&tree);
        let mut children = tree.children.clone();
        let keys: Vec<[i64; 3]> = (0..n).map(|i| tree.geometric_key(i)).collect();
        for i in 0..n {
            children[i].sort_by_key(|&c| (keys[c], sizes[c]));
        }
        let mut depth = vec![0; n];
        let mut order = vec![0];
        let mut k = 0;
        while k < order.len() {
            let i = order[k];
            for &c in &children[i] {
                depth[c] = depth[i] + 1;
                order.push(c);
            }
            k += 1;
        }
        let post: Vec<usize> = order.iter().rev().copied().collect();
        // Preorder in the sorted children's order: a node's subtree is the contiguous run
        // `pre[start[i]..start[i] + sizes[i]]`, the node first.
        let mut pre = Vec::with_capacity(n);
        let mut start = vec![0; n];
        let mut stack = vec![0];
        while let Some(i) = stack.pop() {
            start[i] = pre.len();
            pre.push(i);
            stack.extend(children[i].iter().rev());
        }
        let subtree = |i: usize| &pre[start[i]..start[i] + sizes[i]];
        let mut dir = vec![Vector3::zeros(); n];
        let mut reach = vec![0.0; n];
        let share = fan_shares(&tree, &post, &arc);
        let hand = hands(&tree, &post, &arc, &share);
        let (mut effective, mut factor) = (vec![0.0; n], vec![1.0; n]);
        // Every branch end to end, each in `branch_at[c]..branch_at[c + 1]` (the root's empty).
        let mut branch = Vec::with_capacity(sizes.iter().sum());
        let mut branch_at = vec![0; n + 1];
        for c in 1..n {
            let sub = subtree(c);
            let u = tree.parent[c].expect("below the root");
            dir[c] = direction(&tree, &pos, sub);
            reach[c] = limb_reach(
                &tree,
                sub,
                (&arc, &share, &hand),
                (&mut effective, &mut factor),
            );
            // What `limb_reach` counted of each node's own link (its buffers are this branch's).
            let counted = |x: usize| {
                if x == c {
                    1.0
                } else if hand[x] {
                    0.0
                } else {
                    factor[tree.parent[x].expect("below the hub")]
                }
            };
            let start = branch.len();
            branch.extend(sub.iter().map(|&x| Place {
                node: x,
                at: (arc[x] - arc[u]) / reach[c].max(1e-9),
                depth: depth[x] as f64,
                kind: kind(x),
                rigid: match (tree.fixed[x], tree.children[x].is_empty()) {
                    (false, _) => 0,
                    (true, true) => 1,
                    (true, false) => 2,
                },
                counted: counted(x),
            }));
            // By place (stable: ties stay in the geometric walk order).
            branch[start..].sort_by(|p, q| p.at.total_cmp(&q.at));
            branch_at[c + 1] = branch.len();
        }
        let log_reach = reach.iter().map(|r: &f64| (r + REACH_FLOOR).ln()).collect();
        Self {
            log_reach,
            tree,
            pos,
            dir,
            deepest: depth.iter().copied().max().unwrap_or(0) as f64,
            depth,
            size: sizes,
            branch,
            branch_at,
            inner: post
                .iter()
                .copied()
                .filter(|&i| !children[i].is_empty())
                .collect(),
            children,
            post,
        }
    }

    /// The nodes of `c`'s branch with their places and depths (see the field).
    pub(crate) fn branch(&self, c: usize) -> &[Place] {
        &self.branch[self.branch_at[c]..self.branch_at[c + 1]]
    }

    /// The body's mirror image: its lateral axis flipped. Walk orders stay those of the
    /// original, which are already independent of node order.
    pub(crate) fn mirror(&mut self) {
        for p in &mut self.pos {
            p.y = -p.y;
        }
        for d in &mut self.dir {
            d.y = -d.y;
        }
    }
}

/// Each node's subtree size (itself included), leaves first (a walk down from the root,
/// reversed).
fn subtree_sizes(tree: &Tree) -> Vec<usize> {
    let mut sizes = vec![1usize; tree.pos.len()];
    let mut walk = vec![0];
    let mut k = 0;
    while k < walk.len() {
        walk.extend_from_slice(&tree.children[walk[k]]);
        k += 1;
    }
    for &i in walk.iter().rev() {
        if let Some(p) = tree.parent[i] {
            sizes[p] += sizes[i];
        }
    }
    sizes
}

/// A branch's direction from its hub (`sub`: the branch in preorder, its first node below the
/// hub): towards the centre of its length (each link's midpoint weighted by its length), which
/// says where the limb as a whole goes (legs down from the pelvis, arms out from the chest)
/// rather than where a joint offset points; zero when that centre is at the hub.
fn direction(tree: &Tree, pos: &[Vector3<f64>], sub: &[usize]) -> Vector3<f64> {
    let u = tree.parent[sub[0]].expect("a branch hangs from a hub");
    let (mut sum, mut len) = (Vector3::zeros(), 0.0);
    for &x in sub {
        let p = tree.parent[x].expect("below the hub");
        let l = (pos[x] - pos[p]).norm();
        sum += l * (pos[x] + pos[p]) / 2.0;
        len += l;
    }
    if len > 0.0 {
        let to = sum / len - pos[u];
        if to.norm() > APART {
            return to.normalize();
        }
    }
    Vector3::zeros()
}

/// How much of the arc below each node counts towards its limb's reach (`limb_reach`): 1 for a
/// node with one child or none; for a node where the limb fans out into two or more branches,
/// by how long its longest branch is: nothing up to `FAN.0` body sizes (a gripper's jaws, a
/// person's fingers), all from `FAN.1` (a quadruped's legs from its trunk, an Allegro hand's
/// fingers from its palm), linearly between, so that reaches, and every place along a limb,
/// move continuously with the geometry.
fn fan_shares(tree: &Tree, post: &[usize], arc: &[f64]) -> Vec<f64> {
    // The longest arc below each node (postorder: children first).
    let mut height = vec![0.0f64; arc.len()];
    for &x in post {
        if let Some(p) = tree.parent[x] {
            height[p] = height[p].max(height[x] + arc[x] - arc[p]);
        }
    }
    (0..arc.len())
        .map(|y| {
            if tree.children[y].len() < 2 {
                1.0
            } else {
                ((height[y] - FAN.0) / (FAN.1 - FAN.0)).clamp(0.0, 1.0)
            }
        })
        .collect()
}

/// For each node, whether a hand starts at it: a rigid end (the node is fixed, its parent is
/// not, and everything below it is fixed or past a fan that does not lengthen its limb: a hand
/// body and its short jaws, a person's hand, a fingertip frame) shorter than `HAND_END` of the
/// arc from its parent up to the nearest branch point (its limb's hub, whichever hub a pair is
/// measured from). Lengths as `limb_reach` counts them.
fn hands(tree: &Tree, post: &[usize], arc: &[f64], share: &[f64]) -> Vec<bool> {
    let n = arc.len();
    // rigid[x]: x and what is counted below it are fixed; below[x]: the counted arc below x.
    let (mut rigid, mut below) = (vec![false; n], vec![0.0f64; n]);
    for &x in post {
        let kids = &tree.children[x];
        rigid[x] = tree.fixed[x] && (share[x] == 0.0 || kids.iter().all(|&c| rigid[c]));
        below[x] = share[x]
            * kids
                .iter()
                .map(|&c| arc[c] - arc[x] + below[c])
                .fold(0.0, f64::max);
    }
    let limb_arc = |p: usize| {
        let mut hub = p;
        while let Some(q) = tree.parent[hub] {
            hub = q;
            if tree.children[q].len() >= 2 {
                break;
            }
        }
        arc[p] - arc[hub]
    };
    (0..n)
        .map(|x| {
            tree.parent[x].is_some_and(|p| {
                rigid[x] && !tree.fixed[p] && arc[x] - arc[p] + below[x] < HAND_END * limb_arc(p)
            })
        })
        .collect()
}

/// A limb's reach from its hub: the farthest arc of its nodes (`sub`, the branch in preorder),
/// each edge below a fan counted by the fan's share (`fan_shares`, compounded where fans nest),
/// and nothing of a hand (`hands`).
/// A robot's jaws then do not make its arm longer than a person's, whose hand has none, a
/// gripper body does not make it longer than a person's whose wrist ends it, and elbows and
/// wrists keep their places along it; the fan's and the hand's nodes lie past 1.
fn limb_reach(
    tree: &Tree,
    sub: &[usize],
    (arc, share, hand): (&[f64], &[f64], &[bool]),
    (effective, factor): (&mut [f64], &mut [f64]),
) -> f64 {
    // effective[x]: the counted arc from the hub to x; factor[x]: how much an edge below x
    // counts (buffers shared by every branch, each written before it is read).
    let mut reach = 0.0f64;
    for (k, &x) in sub.iter().enumerate() {
        let p = tree.parent[x].expect("below the hub");
        let (above, mut f) = if k == 0 {
            (0.0, 1.0)
        } else {
            (effective[p], factor[p])
        };
        if k > 0 && hand[x] {
            f = 0.0;
        }
        effective[x] = above + f * (arc[x] - arc[p]);
        factor[x] = f * share[x];
        reach = reach.max(effective[x]);
    }
    reach
}

/// A rigid end shorter than this fraction of its limb's arc up to it is a hand, not a limb
/// segment (`hands`): Baxter's gripper (0.1), a person's hand; DeepMimic's fixed wrist, on a
/// forearm about as long as the upper arm, ends its arm.
const HAND_END: f64 = 0.25;

/// Branches past a fan no longer than the first (body sizes: half the tree's diameter) do not
/// lengthen their limb, from the second on they fully do (`limb_reach`): Baxter's jaws reach
/// 0.11, a person's fingers about 0.1, a quadruped's legs 0.8, an Allegro hand's fingers 1.
const FAN: (f64, f64) = (0.15, 0.3);

pub(crate) fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] {
            best = i;
        }
    }
    best
}
