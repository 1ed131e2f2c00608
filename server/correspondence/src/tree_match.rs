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

use serde::{Deserialize, Serialize};

use crate::assignment::LinearAssignment;
use crate::body_frame::{self, BodyFrame};
use crate::graph::EmbodimentGraph;
use crate::tree_body::{Body, Place, argmax};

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
    /// Weight of how differently much of the two nodes' own links count towards their limbs'
    /// reaches: a limb's joint (all of it) against a node past a gripper's fan or inside a hand
    /// (none of it), which lie at the limb's end alike (a person's wrist against a PR2's finger
    /// joint). Default 0.3.
    pub end_weight: f64,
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
            end_weight: 0.3,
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
/// Two branches whose reaches (plus `tree_body`'s floor of 0.1 body sizes) differ by a factor
/// up to e^`REACH_FREE` (1.65) are alike in length (`TreeConfig::reach_weight`): a jittered copy of a random tree keeps its accuracy (10 cm of
/// jitter: 93.3% of nodes to their copy before the term, 93.4% with it; 91.4% with no free
/// factor), while a person's leg against a mobile base's caster (about 2.4 times as long) differs.
const REACH_FREE: f64 = 0.5;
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
            counted: nx,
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
                kinds += self.cfg.end_weight * (nx - y.counted).abs();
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
        // Between tops of equal value the deeper wins, as below: of co-located frames the last
        // above the first joint (an arm's base, not the mounting block it sits on).
        let roots = 1.0 + self.value(0, 0);
        let mut top = (f64::NEG_INFINITY, (0, 0));
        for &x in &a.post {
            for &y in &b.post {
                let tie = TIE_DEPTH * (a.depth[x] + b.depth[y]) as f64;
                let most = 1.0 + self.bound(x, y) + tie;
                if most < roots || most <= top.0 {
                    continue;
                }
                let value = 1.0 + self.value(x, y) + tie;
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
/// term (within a hand, finger lengths differ between a person and a robot by as much as a stub
/// from a limb; with it, SFU's wrist end took JVRC-1's thumb: people worst 90.9 -> 81.8%) and
/// without the end term (a hand's or an arm's end is all past its limb's reach).
pub(crate) fn match_in_place(a: &EmbodimentGraph, b: &EmbodimentGraph) -> Vec<(usize, usize)> {
    let cfg = &TreeConfig {
        reach_weight: 0.0,
        end_weight: 0.0,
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
