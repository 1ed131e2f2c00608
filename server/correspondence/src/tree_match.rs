//! Any two embodiments matched as trees: a top-down tree mapping with deletions on both sides,
//! scored by scale- and frame-free geometry, for every morphology the humanoid body plan does
//! not describe (quadrupeds, arms with or without grippers or mobile bases, hands, upper bodies).
//!
//! A mapping pairs nodes so that the tree order is kept: if `u` pairs with `v`, everything below
//! `u` pairs with something below `v`, and two disjoint branches of one body go to two disjoint
//! branches of the other (Zhang's constrained tree mapping). Any node may stay unmatched, so a
//! person's legs against a legless robot, a quadruped's motor rotors or a gripper's fingers
//! against a bare flange find nothing rather than something wrong. Each pair `(x, y)` below a
//! matched pair `(u, v)` earns `1 - d / slack`, where `d` adds how differently the two branches
//! leave their hubs (unit vectors in each body's own frame, `body_frame`; only where `u` or `v`
//! has several branches, since along a chain the direction is the rest pose's, not the body's)
//! and how differently far the two nodes lie along their branches (arc length from the hub over
//! the branch's reach): free of scale, names and, along chains, of pose. Pairs at `d >= slack`
//! cannot be made. The best mapping is found exactly by dynamic programming over node pairs,
//! each hub's branches matched to the other's by linear assignment.
//!
//! Chirality: a left hand and a right hand are mirror images, and their anatomical map is the
//! mirror one. The learner is matched as it is and mirrored (its lateral axis flipped); the
//! mirror is taken only when its branches leave their hubs in clearly more similar directions
//! (`MIRROR_MARGIN`), so a bilateral body, which fits its mirror equally well with left and
//! right swapped, keeps its sides.
//!
//! Nothing reads a name; ties are broken by geometry and depth, so X* does not depend on node
//! order (save between frames the geometry cannot tell apart at all, such as sensor frames at
//! one point: `docs/correspondence.md`). Cost: at most about (sum of depths)^2 pair evaluations,
//! far fewer in practice (pairs are evaluated on demand under a bound, `Solve`), twice (as is and
//! mirrored) unless the first fit's branches already agree within `MIRROR_NEEDLESS`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::assignment::LinearAssignment;
use crate::body_frame::{self, BodyFrame};
use crate::graph::EmbodimentGraph;
use crate::tree::{Children, Tree};

/// Settings of the general tree matcher (`[tree]` in the correspondence configuration).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TreeConfig {
    /// Largest difference a pair may have (see `direction_weight`, `arc_weight`). Default 0.5.
    pub slack: f64,
    /// Weight of the difference between the two branches' directions from their hubs (unit
    /// vectors in each body's own frame). Default 0.25.
    pub direction_weight: f64,
    /// Weight of the difference between the two nodes' places along their branches (arc length
    /// from the hub over the branch's reach). Default 1.0.
    pub arc_weight: f64,
    /// Added to a pair of two ranged joints of which one folds one way (an elbow, a knee) and
    /// the other does not (a roll with a symmetric range): their ranges say they are different
    /// kinds of joint. Nothing where either has no range (motion capture). Default 0.15.
    pub fold_weight: f64,
    /// Weight, where a hub has several branches, of how differently long the two branches are
    /// against their own bodies: |ln| of the ratio of their reaches in body sizes, past a free
    /// factor of 1.65 (a person's leg is about one body size, a mobile base's caster a third).
    /// Default 0.5.
    pub reach_weight: f64,
    /// Added to a pair of a fixed frame inside a limb (a fixed joint with something below it: a
    /// mounting block, a palm) and a moving joint: a frame is not a joint. A fixed end (a
    /// person's hand, DeepMimic's wrist) is not such a frame. Default 0.3.
    pub frame_weight: f64,
}

impl Default for TreeConfig {
    fn default() -> Self {
        Self {
            slack: 0.5,
            direction_weight: 0.25,
            arc_weight: 1.0,
            fold_weight: 0.15,
            reach_weight: 0.5,
            frame_weight: 0.3,
        }
    }
}

/// The mirror is taken when its branches' directions disagree less than this fraction of the
/// unmirrored ones' (a bilateral body disagrees equally both ways).
const MIRROR_MARGIN: f64 = 0.5;
/// Matched branches whose directions differ by less than this on average (about 14 degrees) are
/// not worth trying the mirror for: a left hand against a right one disagrees by 0.37 (Allegro),
/// a random tree against its copy jittered by 5 cm by more than this in 13 of 100 pairs (by
/// more than 0.1, the value until 2026-12-24, in 99: the second solve ran almost always).
const MIRROR_NEEDLESS: f64 = 0.25;
/// Two branches whose reaches (plus `REACH_FLOOR`, body sizes, so that short branches are not
/// told apart by millimetres) differ by a factor up to e^`REACH_FREE` (1.65) are alike in length
/// (`TreeConfig::reach_weight`): a jittered copy of a random tree keeps its accuracy (10 cm of
/// jitter: 93.3% of nodes to their copy before the term, 93.4% with it; 91.4% with no free
/// factor), while a person's leg against a mobile base's caster (about 2.4 times as long) differs.
const REACH_FREE: f64 = 0.5;
const REACH_FLOOR: f64 = 0.1;
/// A branch whose centre of length lies closer to its hub than this (body sizes) has no direction.
const APART: f64 = 0.02;
/// Tie-break between candidates the geometry cannot tell apart (co-located joints): the more
/// distal pair wins, by a margin far below any real difference.
const TIE_DEPTH: f64 = 1e-9;

/// What the tree matcher found.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeMatch {
    /// Matched pairs (expert node, learner node), sorted by expert node.
    pub pairs: Vec<(usize, usize)>,
    /// Each side's body frame (how forward was found).
    pub frames: [BodyFrame; 2],
    /// Whether the learner was matched as its mirror image (a left hand against a right one).
    pub mirrored: bool,
    /// The pairs' summed gains over the smaller body's node count, in [0, 1].
    pub confidence: f64,
}

/// One body prepared for matching: positions in its own frame over its size, and each branch's
/// nodes with their places along it.
struct Body {
    tree: Tree,
    pos: Vec<Vector3<f64>>,
    /// For each node: the direction from its parent to its branch's centre of length, a unit
    /// vector in the body frame (zero when that centre is at the parent).
    dir: Vec<Vector3<f64>>,
    /// For each node: the natural log of its branch's reach (`limb_reach`) in body sizes plus
    /// `REACH_FLOOR`, for `TreeConfig::reach_weight`.
    log_reach: Vec<f64>,
    depth: Vec<usize>,
    /// The deepest node's depth.
    deepest: f64,
    /// Each node's subtree size (itself included).
    size: Vec<usize>,
    /// For each node `c`: every node of its branch (`c` and below), sorted by place
    /// (`Body::branch`).
    branch: Vec<Place>,
    /// Where each node's branch lies in `branch`: `branch_at[c]..branch_at[c + 1]`.
    branch_at: Vec<usize>,
    /// Children sorted by geometry, so assignments do not depend on node order.
    children: Children,
    /// Nodes in postorder (children before parents).
    post: Vec<usize>,
    /// The nodes with children, in postorder: the only ones a pair below can be made under.
    inner: Vec<usize>,
}

/// A node of a branch as the dynamic programme reads it, in one place so that its innermost
/// loop touches one array.
#[derive(Clone, Copy, Debug)]
struct Place {
    node: usize,
    /// The arc from the branch's hub to the node over the branch's reach.
    at: f64,
    /// The node's depth in its tree (tie-breaks).
    depth: f64,
    /// Its joint's kind by its range: 0 no range, 1 a range that does not fold one way, 2 one
    /// that does (so a product of 2 is a folding joint against a roll).
    kind: u8,
    /// 0 a moving joint, 1 a fixed end (nothing below), 2 a fixed frame with something below.
    rigid: u8,
}

impl Body {
    fn new(g: &EmbodimentGraph) -> (Self, BodyFrame) {
        let tree = Tree::new(g);
        let frame = body_frame::estimate(&tree);
        (Self::of_tree(tree, g, &frame), frame)
    }

    /// The body with its positions in `frame` (relative to its root).
    fn in_frame(g: &EmbodimentGraph, frame: &BodyFrame) -> Self {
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
        let mut sizes = vec![1usize; n];
        {
            // Subtree sizes, leaves first (a walk down from the root, reversed).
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
        }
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
        for c in 1..n {
            let sub = subtree(c);
            dir[c] = direction(&tree, &pos, sub);
            reach[c] = limb_reach(
                &tree,
                sub,
                (&arc, &share, &hand),
                (&mut effective, &mut factor),
            );
        }
        // Every branch end to end, each in `branch_at[c]..branch_at[c + 1]`.
        let mut branch = Vec::with_capacity(sizes.iter().sum());
        let mut branch_at = vec![0; n + 1];
        for c in 0..n {
            let start = branch.len();
            if let Some(u) = tree.parent[c] {
                branch.extend(subtree(c).iter().map(|&x| Place {
                    node: x,
                    at: (arc[x] - arc[u]) / reach[c].max(1e-9),
                    depth: depth[x] as f64,
                    kind: kind(x),
                    rigid: match (tree.fixed[x], tree.children[x].is_empty()) {
                        (false, _) => 0,
                        (true, true) => 1,
                        (true, false) => 2,
                    },
                }));
                // By place (stable: ties stay in the geometric walk order).
                branch[start..].sort_by(|p, q| p.at.total_cmp(&q.at));
            }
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
    fn branch(&self, c: usize) -> &[Place] {
        &self.branch[self.branch_at[c]..self.branch_at[c + 1]]
    }

    /// The body's mirror image: its lateral axis flipped. Walk orders stay those of the
    /// original, which are already independent of node order.
    fn mirror(&mut self) {
        for p in &mut self.pos {
            p.y = -p.y;
        }
        for d in &mut self.dir {
            d.y = -d.y;
        }
    }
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

fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] {
            best = i;
        }
    }
    best
}

/// The dynamic programme's tables for one pair of bodies, filled on demand from the top pair
/// down: a pair is evaluated only where its bound (one full gain per node of the smaller
/// subtree) could still beat the best candidate found beside it, so most pairs of unlike
/// subtrees are never evaluated. The values, and so X*, are those of the full table.
struct Solve<'a> {
    a: &'a Body,
    b: &'a Body,
    cfg: &'a TreeConfig,
    /// `f[u * nb + v]`: the best score of the subtrees of `u` and `v` given `u` pairs with `v`
    /// (the pair's own gain excluded); NaN until evaluated.
    f: Vec<f64>,
    /// For each (u, v): the chosen (x, y) under each matched child pair.
    choice: Vec<std::ops::Range<usize>>,
    /// The chosen pairs of every (u, v), end to end (`choice` indexes into it).
    chosen: Vec<(usize, usize)>,
    lap: LinearAssignment,
    /// Each branch pair's best value and pair at the hubs being evaluated, a stack shared by
    /// the nested evaluations (each truncates it back to where it started).
    w: Vec<f64>,
    arg: Vec<Option<(usize, usize)>>,
    score: Vec<f64>,
    col4row: Vec<usize>,
    /// The most one pair can add: a full gain and the deepest tie-break.
    unit: f64,
    /// 1 / slack, and 1 / arc_weight (infinite when the arc is not weighed): divisions of the
    /// innermost loop taken out of it.
    per_slack: f64,
    per_arc: f64,
}

impl<'a> Solve<'a> {
    fn new(a: &'a Body, b: &'a Body, cfg: &'a TreeConfig) -> Self {
        let (na, nb) = (a.pos.len(), b.pos.len());
        // A pair with a leaf has nothing below it.
        let mut f = vec![0.0; na * nb];
        for &u in &a.inner {
            for &v in &b.inner {
                f[u * nb + v] = f64::NAN;
            }
        }
        Self {
            a,
            b,
            cfg,
            f,
            choice: vec![0..0; na * nb],
            chosen: Vec::new(),
            lap: LinearAssignment::default(),
            w: Vec::new(),
            arg: Vec::new(),
            score: Vec::new(),
            col4row: Vec::new(),
            unit: 1.0 + TIE_DEPTH * (a.deepest + b.deepest),
            per_slack: 1.0 / cfg.slack,
            per_arc: if cfg.arc_weight > 0.0 {
                1.0 / cfg.arc_weight
            } else {
                f64::INFINITY
            },
        }
    }

    /// At least what the subtrees of `x` and `y` can score below the pair: one unit per node of
    /// the smaller (widened by far more than any rounding, so the bound never cuts a tie).
    fn bound(&self, x: usize, y: usize) -> f64 {
        self.bound_of(self.a.size[x], self.b.size[y])
    }

    /// `bound` for subtrees of these sizes.
    fn bound_of(&self, size_a: usize, size_b: usize) -> f64 {
        (size_a.min(size_b) - 1) as f64 * self.unit * (1.0 + 1e-12) + 1e-12
    }

    /// `f` of (x, y), evaluated if it was not.
    fn value(&mut self, x: usize, y: usize) -> f64 {
        let k = x * self.b.pos.len() + y;
        if self.f[k].is_nan() {
            self.evaluate(x, y);
        }
        self.f[k]
    }

    /// The best pair (x, y) under branches `c` (of a) and `d` (of b), whose directions differ by
    /// `turn`, with what lies below it: its value and the pair (none when nothing gains).
    fn best_pair(&mut self, c: usize, d: usize, turn: f64) -> (f64, Option<(usize, usize)>) {
        let (a, b, slack) = (self.a, self.b, self.cfg.slack);
        let mut best = (0.0, None);
        if turn >= slack {
            return best;
        }
        // Only places along the branch within the slack can pair: a window over d's nodes
        // (sorted by place) that slides with x's place.
        let reach = (slack - turn) * self.per_arc * (1.0 + 1e-9) + 1e-12;
        let ys = b.branch(d);
        let (mut lo, mut hi) = (0, 0);
        let top_gain = 1.0 - turn * self.per_slack;
        let widest = b.size[d];
        for &Place {
            node: x,
            at: ax,
            depth: dx,
            kind: kx,
            rigid: rx,
        } in a.branch(c)
        {
            // No pair under x can beat the best so far (ties keep the first), so skipping it
            // changes nothing.
            if top_gain + self.bound_of(a.size[x], widest) + TIE_DEPTH * (dx + b.deepest) <= best.0
            {
                continue;
            }
            while lo < ys.len() && ys[lo].at <= ax - reach {
                lo += 1;
            }
            hi = hi.max(lo);
            while hi < ys.len() && ys[hi].at < ax + reach {
                hi += 1;
            }
            for k in lo..hi {
                let y = ys[k];
                // A pair's gain: 1 - d / slack, d from the two branches' directions and the two
                // nodes' places along them.
                let mut kinds = if kx * y.kind == 2 {
                    self.cfg.fold_weight
                } else {
                    0.0
                };
                if (rx == 2 && y.rigid == 0) || (rx == 0 && y.rigid == 2) {
                    kinds += self.cfg.frame_weight;
                }
                let dist = turn + self.cfg.arc_weight * (ax - y.at).abs() + kinds;
                if dist < slack {
                    let gain = 1.0 - dist * self.per_slack;
                    let tie = TIE_DEPTH * (dx + y.depth);
                    if gain + self.bound(x, y.node) + tie <= best.0 {
                        continue;
                    }
                    let value = gain + self.value(x, y.node) + tie;
                    if value > best.0 {
                        best = (value, Some((x, y.node)));
                    }
                }
            }
        }
        best
    }

    /// Fills `f` and `choice` of (u, v), both with children.
    fn evaluate(&mut self, u: usize, v: usize) {
        let (a, b) = (self.a, self.b);
        let nb = b.pos.len();
        let (cu, cv) = (&a.children[u], &b.children[v]);
        // A chain against a chain: one branch pair, nothing to assign.
        if let ([c], [d]) = (cu, cv) {
            let (value, pair) = self.best_pair(*c, *d, 0.0);
            let start = self.chosen.len();
            self.f[u * nb + v] = 0.0;
            if let Some(p) = pair {
                self.f[u * nb + v] = value;
                self.chosen.push(p);
            }
            self.choice[u * nb + v] = start..self.chosen.len();
            return;
        }
        // Each child branch of u against each of v: the best pair (x, y) inside them.
        let base = self.w.len();
        // Which branch is which matters only at a hub: along a chain the direction is the
        // pose's.
        let hub = cu.len() > 1 || cv.len() > 1;
        for &c in cu {
            for &d in cv {
                let turn = if hub {
                    self.cfg.direction_weight * (a.dir[c] - b.dir[d]).norm()
                        + self.cfg.reach_weight
                            * ((a.log_reach[c] - b.log_reach[d]).abs() - REACH_FREE).max(0.0)
                } else {
                    0.0
                };
                let best = self.best_pair(c, d, turn);
                self.w.push(best.0);
                self.arg.push(best.1);
            }
        }
        // Assign branches to branches (rows: the side with fewer).
        let (nu, nv) = (cu.len(), cv.len());
        let transpose = nu > nv;
        let (nr, nc) = if transpose { (nv, nu) } else { (nu, nv) };
        let w = &self.w[base..];
        self.score.clear();
        if transpose {
            self.score.extend(
                (0..nr)
                    .flat_map(|r| (0..nc).map(move |c| (c, r)))
                    .map(|(c, r)| w[c * nv + r]),
            );
        } else {
            self.score.extend_from_slice(w);
        }
        self.col4row.clear();
        self.col4row.resize(nr, 0);
        if nr == 1 {
            // One branch against several (a chain meeting a hub): the best of them.
            self.col4row[0] = argmax(&self.score);
        } else {
            self.lap.maximize(&self.score, nr, nc, &mut self.col4row);
        }
        let mut total = 0.0;
        let start = self.chosen.len();
        for (r, &c) in self.col4row.iter().enumerate() {
            let (i, j) = if transpose { (c, r) } else { (r, c) };
            if let Some(p) = self.arg[base + i * nv + j] {
                total += self.w[base + i * nv + j];
                self.chosen.push(p);
            }
        }
        self.w.truncate(base);
        self.arg.truncate(base);
        self.f[u * nb + v] = total;
        self.choice[u * nb + v] = start..self.chosen.len();
    }

    fn run(&mut self) -> (f64, Vec<(usize, usize)>) {
        let (a, b) = (self.a, self.b);
        let nb = b.pos.len();
        // The top pair: any (x, y), what lies above both unmatched; the roots' pair is a
        // candidate, so nothing whose bound falls short of it can be the top (every other
        // pair whose bound reaches it or the best found so far is evaluated, in postorder).
        let roots = 1.0 + self.value(0, 0);
        let mut top = (f64::NEG_INFINITY, (0, 0));
        for &x in &a.post {
            for &y in &b.post {
                let tie = TIE_DEPTH * (a.depth[x] + b.depth[y]) as f64;
                let most = 1.0 + self.bound(x, y) - tie;
                if most < roots || most <= top.0 {
                    continue;
                }
                let value = 1.0 + self.value(x, y) - tie;
                if value > top.0 {
                    top = (value, (x, y));
                }
            }
        }
        let mut pairs = Vec::new();
        let mut stack = vec![top.1];
        while let Some((x, y)) = stack.pop() {
            pairs.push((x, y));
            stack.extend(self.chosen[self.choice[x * nb + y].clone()].iter().copied());
        }
        pairs.sort_unstable();
        (top.0, pairs)
    }
}

/// How far the directions of matched branches disagree: summed over pairs below a hub, and
/// how many pairs that is.
fn disagreement(a: &Body, b: &Body, pairs: &[(usize, usize)]) -> (f64, usize) {
    pairs
        .iter()
        .filter(|&&(x, y)| x != 0 && y != 0)
        .filter(|&&(x, y)| {
            let (u, v) = (a.tree.parent[x].unwrap(), b.tree.parent[y].unwrap());
            a.children[u].len() > 1 || b.children[v].len() > 1
        })
        .fold((0.0, 0), |(sum, k), &(x, y)| {
            (sum + (a.dir[x] - b.dir[y]).norm(), k + 1)
        })
}

/// Two bodies whose positions already share one frame (a hand each, turned the same way by the
/// caller), matched as trees with no frame of their own estimated and no mirror tried: the
/// pairs, the roots' own pair included when it is made. The default settings without the reach
/// term: within a hand, finger lengths differ between a person and a robot by as much as a stub
/// from a limb (with it, SFU's wrist end took JVRC-1's thumb: people worst 90.9 -> 81.8%).
pub(crate) fn match_in_place(a: &EmbodimentGraph, b: &EmbodimentGraph) -> Vec<(usize, usize)> {
    let cfg = &TreeConfig {
        reach_weight: 0.0,
        ..TreeConfig::default()
    };
    let frame = BodyFrame {
        rotation: nalgebra::Rotation3::identity(),
        forward: body_frame::Forward::Convention,
    };
    let (a, b) = (Body::in_frame(a, &frame), Body::in_frame(b, &frame));
    Solve::new(&a, &b, cfg).run().1
}

/// Matches any two graphs as trees (see the module's documentation).
pub fn match_trees(
    expert: &EmbodimentGraph,
    learner: &EmbodimentGraph,
    cfg: &TreeConfig,
) -> TreeMatch {
    let (a, fa) = Body::new(expert);
    let (mut b, fb) = Body::new(learner);
    let (score, pairs) = Solve::new(&a, &b, cfg).run();
    let (turned, hubs) = disagreement(&a, &b, &pairs);
    // Branches that already agree this well leave the mirror nothing to win (it must halve
    // their disagreement): the second solve is spared.
    let mut mirror = None;
    if turned > MIRROR_NEEDLESS * hubs as f64 {
        b.mirror();
        let (score_m, pairs_m) = Solve::new(&a, &b, cfg).run();
        if disagreement(&a, &b, &pairs_m).0 < MIRROR_MARGIN * turned {
            mirror = Some((score_m, pairs_m));
        }
    }
    let mirrored = mirror.is_some();
    let (score, pairs) = mirror.unwrap_or((score, pairs));
    let smaller = expert.len().min(learner.len()).max(1) as f64;
    TreeMatch {
        pairs,
        frames: [fa, fb],
        mirrored,
        confidence: (score / smaller).clamp(0.0, 1.0),
    }
}
