//! Solving the QAP of Eq. 1 under the inexact constraints: IPFP (Leordeanu et al. 2009) from
//! several starts, then a discrete local search (relocate / swap moves) on the best assignment.
//!
//! Plain IPFP stops at the first fixed point of its linear-assignment iteration, which on
//! skeleton pairs is often a poor one; a second start and a 2-exchange local search cost a few
//! microseconds and reach the optimum on the instances we measure (see `bench/match`).

use serde::{Deserialize, Serialize};

use crate::affinity::{Affinity, AffinityConfig, NO_EDGE};
use crate::assignment::LinearAssignment;
use crate::graph::EmbodimentGraph;
use crate::se3::PoseMetric;

/// Where an IPFP run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// Every entry 1 / n2 (the classic IPFP start).
    Uniform,
    /// The linear assignment that maximises the node affinity K^v alone.
    NodeAffinity,
}

/// Solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// IPFP iterations per start. Default 50.
    pub max_iterations: usize,
    /// IPFP starts, each run to convergence; the best discrete solution is kept.
    /// Default `["node_affinity", "uniform"]`.
    pub starts: Vec<Start>,
    /// Improve the best assignment by relocate and swap moves until none helps. Default true.
    pub local_search: bool,
    /// Iterated local search: this many times, kick the best assignment (swap three random pairs
    /// of nodes), hill-climb again and keep the result if it is better. Deterministic (fixed
    /// seed). Default 0.
    pub kicks: usize,
    /// Also try depth-two moves (a losing swap of nearby nodes repaired by moving a neighbour to
    /// a free node). Better objectives on some skeleton pairs for about 6 us more. Default false.
    pub deep_moves: bool,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            starts: vec![Start::NodeAffinity, Start::Uniform],
            local_search: true,
            kicks: 0,
            deep_moves: false,
        }
    }
}

/// A solution of Eq. 1: the assignment and its objective.
#[derive(Clone, Debug, PartialEq)]
pub struct Matching {
    /// For each node of graph 1, its node in graph 2, or `None` when graph 1 is the larger graph
    /// and this node is left unmatched.
    pub assignment: Vec<Option<usize>>,
    /// vec(X)^T K vec(X).
    pub objective: f64,
    /// IPFP iterations spent over all starts.
    pub iterations: usize,
}

/// Reusable solver state: repeated solves (per frame, per instance) do not allocate once warm.
#[derive(Clone, Debug, Default)]
pub struct Solver {
    config: SolverConfig,
    lap: LinearAssignment,
    x: Vec<f64>,
    g: Vec<f64>,
    kb: Vec<f64>,
    cols: Vec<usize>,
    prev: Vec<usize>,
    best: Vec<usize>,
    owner: Vec<usize>,
    scores: Vec<f64>,
    /// Columns no row holds, kept by `move_row`.
    free: Vec<usize>,
    /// The best assignment while a kick is tried.
    saved: Vec<usize>,
    /// See [`Solver::refresh_free_gain`].
    free_gain: Vec<f64>,
}

const UNMATCHED: usize = usize::MAX;

impl Solver {
    /// A solver with these settings.
    pub fn new(config: SolverConfig) -> Self {
        Self {
            config,
            ..Self::default()
        }
    }

    /// Solves Eq. 1: the smaller graph's nodes are each matched exactly once, the larger graph's
    /// at most once, whichever of the two is graph 1.
    pub fn solve(&mut self, aff: &Affinity) -> Matching {
        let (n1, n2) = aff.shape();
        if n1 == 0 || n2 == 0 {
            return Matching {
                assignment: vec![None; n1],
                objective: 0.0,
                iterations: 0,
            };
        }
        if n1 <= n2 {
            let (cols, objective, iterations) = self.solve_oriented(aff);
            Matching {
                assignment: cols.iter().map(|&c| Some(c)).collect(),
                objective,
                iterations,
            }
        } else {
            self.solve_swapped(&aff.transposed(), n1)
        }
    }

    /// Solves a problem whose rows are graph 2 (the smaller) and maps the answer back to the
    /// `n1` nodes of graph 1.
    fn solve_swapped(&mut self, swapped: &Affinity, n1: usize) -> Matching {
        let (cols, objective, iterations) = self.solve_oriented(swapped);
        let mut assignment = vec![None; n1];
        for (r, &c) in cols.iter().enumerate() {
            assignment[c] = Some(r);
        }
        Matching {
            assignment,
            objective,
            iterations,
        }
    }

    /// Builds the affinity of two graphs (Eq. 3) and solves it, like `solve(&Affinity::new(..))`
    /// but with the affinity laid out smaller graph first, so nothing is transposed.
    pub fn solve_graphs(
        &mut self,
        g1: &EmbodimentGraph,
        g2: &EmbodimentGraph,
        cfg: &AffinityConfig,
        metric: &PoseMetric,
    ) -> Matching {
        if g1.len() <= g2.len() {
            return self.solve(&Affinity::new(g1, g2, cfg, metric));
        }
        // Eq. 3 is symmetric in the two graphs: the swapped affinity is the transposed one.
        self.solve_swapped(&Affinity::new(g2, g1, cfg, metric), g1.len())
    }

    /// Rows (graph 1) are no more than columns here.
    fn solve_oriented(&mut self, aff: &Affinity) -> (Vec<usize>, f64, usize) {
        let (nr, nc) = aff.shape();
        let size = nr * nc;
        self.x.resize(size, 0.0);
        self.g.resize(size, 0.0);
        self.kb.resize(size, 0.0);
        self.cols.resize(nr, 0);
        self.prev.resize(nr, 0);
        self.best.resize(nr, 0);
        let mut best_score = f64::NEG_INFINITY;
        let mut iterations = 0;
        // Indexing, not iterating, keeps `self` free for the runs; no starts means one uniform start.
        for k in 0..self.config.starts.len().max(1) {
            let start = self.config.starts.get(k).copied().unwrap_or(Start::Uniform);
            match start {
                Start::Uniform => {
                    self.x.iter_mut().for_each(|v| *v = 1.0 / nc as f64);
                    aff.product(&self.x, &mut self.g);
                }
                Start::NodeAffinity => {
                    self.lap.maximize(&aff.kv, nr, nc, &mut self.cols);
                    set_one_hot(&mut self.x, &self.cols, nc);
                    aff.product_assignment(&self.cols, &mut self.g);
                }
            }
            iterations += self.ipfp(aff, &mut best_score);
        }
        if self.config.local_search {
            best_score = self.local_search(aff);
            let mut state = 0x9E37_79B9_7F4A_7C15u64;
            let mut next = |n: usize| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state % n as u64) as usize
            };
            for _ in 0..self.config.kicks {
                if nr < 2 {
                    break;
                }
                self.saved.clone_from(&self.best);
                for _ in 0..3 {
                    let (i, j) = (next(nr), next(nr));
                    self.best.swap(i, j);
                }
                let score = self.local_search(aff);
                if score > best_score + 1e-12 {
                    best_score = score;
                } else {
                    self.best.clone_from(&self.saved);
                }
            }
        }
        (self.best.clone(), best_score, iterations)
    }

    /// One IPFP run from `self.x` with `self.g = K x`; updates `self.best` when it finds a better
    /// discrete solution.
    fn ipfp(&mut self, aff: &Affinity, best_score: &mut f64) -> usize {
        let (nr, nc) = aff.shape();
        self.prev.iter_mut().for_each(|c| *c = UNMATCHED);
        // K is linear, so the gradient follows x along the line search, g <- (1 - t) g + t K b:
        // each iteration costs one sparse product with the discrete b, never a full K x.
        for it in 0..self.config.max_iterations.max(1) {
            self.lap.maximize(&self.g, nr, nc, &mut self.cols);
            aff.product_assignment(&self.cols, &mut self.kb);
            // b is one-hot at cols; with d = b - x: C = g.d, D = d.(Kb - g), S(b) = b.Kb.
            let mut c = 0.0;
            let mut d = 0.0;
            let mut score_b = 0.0;
            for r in 0..nr {
                let row = r * nc;
                let col = row + self.cols[r];
                score_b += self.kb[col];
                c += self.g[col];
                d += self.kb[col] - self.g[col];
            }
            for k in 0..nr * nc {
                c -= self.g[k] * self.x[k];
                d -= self.x[k] * (self.kb[k] - self.g[k]);
            }
            if score_b > *best_score {
                *best_score = score_b;
                self.best.copy_from_slice(&self.cols);
            }
            let same = self.cols == self.prev;
            if c <= 1e-12 * score_b.abs().max(1e-300) || same {
                return it + 1;
            }
            let t = if d >= 0.0 { 1.0 } else { (-c / d).min(1.0) };
            if t >= 1.0 {
                set_one_hot(&mut self.x, &self.cols, nc);
                self.g.copy_from_slice(&self.kb);
            } else {
                for v in self.x.iter_mut() {
                    *v *= 1.0 - t;
                }
                for r in 0..nr {
                    self.x[r * nc + self.cols[r]] += t;
                }
                for (g, kb) in self.g.iter_mut().zip(&self.kb) {
                    *g = (1.0 - t) * *g + t * kb;
                }
            }
            self.prev.copy_from_slice(&self.cols);
        }
        self.config.max_iterations.max(1)
    }

    /// 2 K^e[c, d] for graph-1 edge c when its ends sit on graph-2 nodes x and y joined by edge d;
    /// 0 when x and y are not adjacent.
    #[inline]
    fn edge_term(aff: &Affinity, c: usize, x: usize, y: usize) -> f64 {
        let e = aff.edge2_of[x * aff.n2 + y];
        if e == NO_EDGE {
            0.0
        } else {
            2.0 * aff.ke[c * aff.edges2.len() + e as usize]
        }
    }

    /// Fills `self.scores[i * nc + a]`: the objective terms of row i were it at column a, every
    /// other row staying where `self.best` has it (K^v[i,a] plus the edge terms to its neighbours).
    fn fill_scores(&mut self, aff: &Affinity) {
        let (nr, nc) = aff.shape();
        self.scores.resize(nr * nc, 0.0);
        for i in 0..nr {
            let row = &mut self.scores[i * nc..(i + 1) * nc];
            row.copy_from_slice(&aff.kv[i * nc..(i + 1) * nc]);
            for &(j, c) in &aff.adj1[aff.adj1_start[i]..aff.adj1_start[i + 1]] {
                let b = self.best[j];
                // Only graph-2 neighbours of b can form an edge with it.
                for &(a, d) in &aff.adj2[aff.adj2_start[b]..aff.adj2_start[b + 1]] {
                    row[a] += 2.0 * aff.ke[c * aff.edges2.len() + d];
                }
            }
        }
    }

    /// The graph-1 edge joining rows i and j, if any.
    fn edge1_between(aff: &Affinity, i: usize, j: usize) -> Option<usize> {
        aff.adj1[aff.adj1_start[i]..aff.adj1_start[i + 1]]
            .iter()
            .find(|&&(k, _)| k == j)
            .map(|&(_, c)| c)
    }

    /// Moves row i from its column to `to`, keeping `owner` and the neighbours' scores current.
    fn move_row(&mut self, aff: &Affinity, i: usize, to: usize) {
        let nc = aff.n2;
        let m2 = aff.edges2.len();
        let from = self.best[i];
        if self.owner[from] == i {
            self.owner[from] = UNMATCHED;
            self.free.push(from);
        }
        if self.owner[to] == UNMATCHED
            && let Some(k) = self.free.iter().position(|&f| f == to)
        {
            self.free.swap_remove(k);
        }
        self.owner[to] = i;
        self.best[i] = to;
        for &(k, c) in &aff.adj1[aff.adj1_start[i]..aff.adj1_start[i + 1]] {
            let row = &mut self.scores[k * nc..(k + 1) * nc];
            for &(x, d) in &aff.adj2[aff.adj2_start[from]..aff.adj2_start[from + 1]] {
                row[x] -= 2.0 * aff.ke[c * m2 + d];
            }
            for &(x, d) in &aff.adj2[aff.adj2_start[to]..aff.adj2_start[to + 1]] {
                row[x] += 2.0 * aff.ke[c * m2 + d];
            }
        }
    }

    /// One sweep over all moves, applying each improving one at once: relocate a row to a free
    /// column, swap two rows, and the ejection chain (row i takes row j's column, j moves to a
    /// free column). Returns whether anything moved.
    fn sweep(&mut self, aff: &Affinity) -> bool {
        let (nr, nc) = aff.shape();
        let eps = 1e-12;
        let mut moved = false;
        for i in 0..nr {
            for k in 0..self.free.len() {
                let f = self.free[k];
                if self.scores[i * nc + f] > self.scores[i * nc + self.best[i]] + eps {
                    self.move_row(aff, i, f);
                    moved = true;
                    break;
                }
            }
        }
        self.refresh_free_gain(nc);
        for i in 0..nr {
            for j in 0..nr {
                if i == j {
                    continue;
                }
                let link = Self::edge1_between(aff, i, j);
                let s = |me: &Self, r: usize, a: usize| me.scores[r * nc + a];
                if i < j {
                    let (a, b) = (self.best[i], self.best[j]);
                    // The scores see the other row at its old column; correct the i-j edge term.
                    let mut delta = s(self, i, b) + s(self, j, a) - s(self, i, a) - s(self, j, b);
                    if let Some(c) = link {
                        delta += 2.0 * Self::edge_term(aff, c, a, b);
                    }
                    if delta > eps {
                        self.move_row(aff, j, a);
                        self.move_row(aff, i, b);
                        self.refresh_free_gain(nc);
                        moved = true;
                    }
                }
                // Without an i-j edge the ejection gain separates: i's gain from taking j's
                // column plus j's best gain from a free column. Skip the pair when that is <= 0.
                if link.is_none()
                    && s(self, i, self.best[j]) - s(self, i, self.best[i]) + self.free_gain[j]
                        <= eps
                {
                    continue;
                }
                for k in 0..self.free.len() {
                    let f = self.free[k];
                    let (a, b) = (self.best[i], self.best[j]);
                    let mut delta = s(self, i, b) - s(self, i, a) - s(self, j, b) + s(self, j, f);
                    if let Some(c) = link {
                        delta += Self::edge_term(aff, c, b, f) + Self::edge_term(aff, c, a, b)
                            - Self::edge_term(aff, c, a, f);
                    }
                    if delta > eps {
                        self.move_row(aff, j, f);
                        self.move_row(aff, i, b);
                        self.refresh_free_gain(nc);
                        moved = true;
                        break;
                    }
                }
            }
        }
        moved
    }

    /// Depth-two moves, tried once plain moves are exhausted: swap two rows that are adjacent or
    /// share a neighbour in graph 1 even when that loses, then move one of their neighbours to a
    /// free column; keep both when together they gain. This is the shift a chain of
    /// near-coincident nodes needs (H1's hip yaw / roll / pitch against one human hip).
    fn compound_sweep(&mut self, aff: &Affinity) -> bool {
        if self.free.is_empty() {
            return false;
        }
        let nc = aff.n2;
        let eps = 1e-12;
        let mut moved = false;
        self.refresh_free_gain(nc);
        let max_ke = aff.ke.iter().copied().fold(0.0, f64::max);
        for j in 0..aff.n1 {
            let nbrs = &aff.adj1[aff.adj1_start[j]..aff.adj1_start[j + 1]];
            // Pairs (j, neighbour) and (neighbour, neighbour) around j; each adjacent pair is
            // visited from its lower end only.
            for x in 0..nbrs.len() {
                for y in x..=nbrs.len() {
                    let (i, k) = if y == nbrs.len() {
                        (j, nbrs[x].0)
                    } else if y == x {
                        continue;
                    } else {
                        (nbrs[x].0, nbrs[y].0)
                    };
                    if y == nbrs.len() && k < j {
                        continue;
                    }
                    if self.try_compound(aff, i, k, nc, eps, max_ke) {
                        moved = true;
                        self.refresh_free_gain(nc);
                    }
                }
            }
        }
        // Both ends of a graph-1 edge to two free columns at once.
        for (c, &[i, k]) in aff.edges1.iter().enumerate() {
            let (a, b) = (self.best[i], self.best[k]);
            let p = |x: usize, y: usize| Self::edge_term(aff, c, x, y);
            let mut found = None;
            for &f1 in &self.free {
                for &f2 in &self.free {
                    if f1 == f2 {
                        continue;
                    }
                    let stale = self.scores[i * nc + f1] - self.scores[i * nc + a]
                        + self.scores[k * nc + f2]
                        - self.scores[k * nc + b];
                    let delta = stale + p(f1, f2) + p(a, b) - p(f1, b) - p(a, f2);
                    if delta > eps {
                        found = Some((f1, f2));
                        break;
                    }
                }
                if found.is_some() {
                    break;
                }
            }
            if let Some((f1, f2)) = found {
                self.move_row(aff, i, f1);
                self.move_row(aff, k, f2);
                moved = true;
            }
        }
        moved
    }

    /// Swap rows i and k, then relocate the neighbour of either that gains most; undo unless the
    /// two moves together gain.
    fn try_compound(
        &mut self,
        aff: &Affinity,
        i: usize,
        k: usize,
        nc: usize,
        eps: f64,
        max_ke: f64,
    ) -> bool {
        let (a, b) = (self.best[i], self.best[k]);
        let s = |me: &Self, r: usize, c: usize| me.scores[r * nc + c];
        let mut delta = s(self, i, b) + s(self, k, a) - s(self, i, a) - s(self, k, b);
        if let Some(c) = Self::edge1_between(aff, i, k) {
            delta += 2.0 * Self::edge_term(aff, c, a, b);
        }
        // Bound the follow-up without trying it: a neighbour's gain from a free column changes
        // only through its edges to i and k, each worth at most 2 K^e before and after the swap.
        let mut bound = f64::NEG_INFINITY;
        for r in [i, k] {
            for &(j, _) in &aff.adj1[aff.adj1_start[r]..aff.adj1_start[r + 1]] {
                if j != i && j != k {
                    bound = bound.max(self.free_gain[j] + 8.0 * max_ke);
                }
            }
        }
        if delta + bound <= eps {
            return false;
        }
        self.move_row(aff, k, a);
        self.move_row(aff, i, b);
        let mut best = (f64::NEG_INFINITY, usize::MAX, usize::MAX);
        for r in [i, k] {
            for &(j, _) in &aff.adj1[aff.adj1_start[r]..aff.adj1_start[r + 1]] {
                if j == i || j == k {
                    continue;
                }
                let cur = s(self, j, self.best[j]);
                for &f in &self.free {
                    let gain = s(self, j, f) - cur;
                    if gain > best.0 {
                        best = (gain, j, f);
                    }
                }
            }
        }
        if best.1 != usize::MAX && delta + best.0 > eps {
            self.move_row(aff, best.1, best.2);
            return true;
        }
        self.move_row(aff, k, b);
        self.move_row(aff, i, a);
        false
    }

    /// `free_gain[j]`: the most row j gains by moving to a free column (-inf when none is free).
    fn refresh_free_gain(&mut self, nc: usize) {
        let nr = self.best.len();
        self.free_gain.clear();
        for j in 0..nr {
            let cur = self.scores[j * nc + self.best[j]];
            let best = self
                .free
                .iter()
                .map(|&f| self.scores[j * nc + f])
                .fold(f64::NEG_INFINITY, f64::max);
            self.free_gain.push(best - cur);
        }
    }

    /// Hill-climbs `self.best` until a whole [`Self::sweep`] finds no improving move.
    fn local_search(&mut self, aff: &Affinity) -> f64 {
        let nc = aff.n2;
        self.owner.clear();
        self.owner.resize(nc, UNMATCHED);
        for (r, &c) in self.best.iter().enumerate() {
            self.owner[c] = r;
        }
        self.free.clear();
        self.free
            .extend((0..nc).filter(|&c| self.owner[c] == UNMATCHED));
        self.fill_scores(aff);
        for _ in 0..100 {
            if !(self.sweep(aff) || self.config.deep_moves && self.compound_sweep(aff)) {
                break;
            }
        }
        aff.objective_assignment(&self.best)
    }
}

fn set_one_hot(x: &mut [f64], cols: &[usize], nc: usize) {
    x.iter_mut().for_each(|v| *v = 0.0);
    for (r, &c) in cols.iter().enumerate() {
        x[r * nc + c] = 1.0;
    }
}
