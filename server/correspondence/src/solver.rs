//! Solving the QAP of Eq. 1 under the inexact constraints: IPFP (Leordeanu et al. 2009) from
//! several starts, then a discrete local search (relocate / swap moves) on the best assignment.
//!
//! Plain IPFP stops at the first fixed point of its linear-assignment iteration, which on
//! skeleton pairs is often a poor one; a second start and a 2-exchange local search cost a few
//! microseconds and reach the optimum on the instances we measure (see `bench/match`).

use serde::{Deserialize, Serialize};

use crate::affinity::{Affinity, NO_EDGE};
use crate::assignment::LinearAssignment;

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
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self { max_iterations: 50, starts: vec![Start::NodeAffinity, Start::Uniform], local_search: true }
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
}

const UNMATCHED: usize = usize::MAX;

impl Solver {
    /// A solver with these settings.
    pub fn new(config: SolverConfig) -> Self {
        Self { config, ..Self::default() }
    }

    /// Solves Eq. 1: the smaller graph's nodes are each matched exactly once, the larger graph's
    /// at most once, whichever of the two is graph 1.
    pub fn solve(&mut self, aff: &Affinity) -> Matching {
        let (n1, n2) = aff.shape();
        if n1 == 0 || n2 == 0 {
            return Matching { assignment: vec![None; n1], objective: 0.0, iterations: 0 };
        }
        if n1 <= n2 {
            let (cols, objective, iterations) = self.solve_oriented(aff);
            Matching { assignment: cols.iter().map(|&c| Some(c)).collect(), objective, iterations }
        } else {
            let t = aff.transposed();
            let (cols, objective, iterations) = self.solve_oriented(&t);
            let mut assignment = vec![None; n1];
            for (r, &c) in cols.iter().enumerate() {
                assignment[c] = Some(r);
            }
            Matching { assignment, objective, iterations }
        }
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
        let starts = if self.config.starts.is_empty() { vec![Start::Uniform] } else { self.config.starts.clone() };
        for start in starts {
            match start {
                Start::Uniform => self.x.iter_mut().for_each(|v| *v = 1.0 / nc as f64),
                Start::NodeAffinity => {
                    self.lap.maximize(&aff.kv, nr, nc, &mut self.cols);
                    set_one_hot(&mut self.x, &self.cols, nc);
                }
            }
            iterations += self.ipfp(aff, &mut best_score);
        }
        if self.config.local_search {
            best_score = self.local_search(aff);
        }
        (self.best.clone(), best_score, iterations)
    }

    /// One IPFP run from `self.x`; updates `self.best` when it finds a better discrete solution.
    fn ipfp(&mut self, aff: &Affinity, best_score: &mut f64) -> usize {
        let (nr, nc) = aff.shape();
        self.prev.iter_mut().for_each(|c| *c = UNMATCHED);
        for it in 0..self.config.max_iterations.max(1) {
            aff.product(&self.x, &mut self.g);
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
            } else {
                for v in self.x.iter_mut() {
                    *v *= 1.0 - t;
                }
                for r in 0..nr {
                    self.x[r * nc + self.cols[r]] += t;
                }
            }
            self.prev.copy_from_slice(&self.cols);
        }
        self.config.max_iterations.max(1)
    }

    /// Score of putting row i at column a given every other row where `self.best` has it:
    /// K^v[i,a] plus twice K^e for each graph-1 edge at i whose other end lands on a graph-2
    /// neighbour of a.
    fn row_score(&self, aff: &Affinity, i: usize, a: usize) -> f64 {
        let nc = aff.n2;
        let m2 = aff.edges2.len();
        let mut s = aff.kv[i * nc + a];
        for &(j, c) in &aff.adj1[aff.adj1_start[i]..aff.adj1_start[i + 1]] {
            let e = aff.edge2_of[a * nc + self.best[j]];
            if e != NO_EDGE {
                s += 2.0 * aff.ke[c * m2 + e as usize];
            }
        }
        s
    }

    /// The part of the objective that depends on rows i and j (i != j): both row scores, minus
    /// the i-j edge term that both of them count.
    fn pair_score(&self, aff: &Affinity, i: usize, j: usize) -> f64 {
        let nc = aff.n2;
        let mut s = self.row_score(aff, i, self.best[i]) + self.row_score(aff, j, self.best[j]);
        if let Some(&(_, c)) = aff.adj1[aff.adj1_start[i]..aff.adj1_start[i + 1]].iter().find(|&&(k, _)| k == j) {
            let e = aff.edge2_of[self.best[i] * nc + self.best[j]];
            if e != NO_EDGE {
                s -= 2.0 * aff.ke[c * aff.edges2.len() + e as usize];
            }
        }
        s
    }

    /// Tries moving rows i and j to columns (a, b); keeps the move if it raises the objective.
    fn try_pair_move(&mut self, aff: &Affinity, i: usize, j: usize, a: usize, b: usize) -> bool {
        let (old_a, old_b) = (self.best[i], self.best[j]);
        let before = self.pair_score(aff, i, j);
        self.best[i] = a;
        self.best[j] = b;
        if self.pair_score(aff, i, j) > before + 1e-12 {
            for col in [old_a, old_b] {
                self.owner[col] = UNMATCHED;
            }
            self.owner[a] = i;
            self.owner[b] = j;
            return true;
        }
        self.best[i] = old_a;
        self.best[j] = old_b;
        false
    }

    /// Hill-climbs `self.best` until no move helps: relocating a row to a free column, swapping
    /// two rows, or an ejection chain (row i takes row j's column, j moves to a free column).
    fn local_search(&mut self, aff: &Affinity) -> f64 {
        let (nr, nc) = aff.shape();
        self.owner.clear();
        self.owner.resize(nc, UNMATCHED);
        for (r, &c) in self.best.iter().enumerate() {
            self.owner[c] = r;
        }
        for _pass in 0..100 {
            let mut improved = false;
            for i in 0..nr {
                let cur = self.row_score(aff, i, self.best[i]);
                for f in 0..nc {
                    if self.owner[f] == UNMATCHED && self.row_score(aff, i, f) > cur + 1e-12 {
                        self.owner[self.best[i]] = UNMATCHED;
                        self.owner[f] = i;
                        self.best[i] = f;
                        improved = true;
                        break;
                    }
                }
            }
            for i in 0..nr {
                for j in 0..nr {
                    if i == j {
                        continue;
                    }
                    if i < j {
                        let (a, b) = (self.best[i], self.best[j]);
                        improved |= self.try_pair_move(aff, i, j, b, a);
                    }
                    for f in 0..nc {
                        if self.owner[f] == UNMATCHED {
                            let b = self.best[j];
                            if self.try_pair_move(aff, i, j, b, f) {
                                improved = true;
                                break;
                            }
                        }
                    }
                }
            }
            if !improved {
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
