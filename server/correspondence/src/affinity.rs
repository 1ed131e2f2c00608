//! The affinities of Eq. 3 and the factorised QAP matrix of Eq. 2, used through products only.
//!
//! With H = [G, I] and L as in Eq. 2, K = (H2 ⊗ H1) diag(vec L) (H2 ⊗ H1)^T has exactly two kinds
//! of non-zero entries: K[(i,a),(i,a)] = K^v[i,a], and K[(i,a),(j,b)] = K^e[c,d] for an edge
//! c = {i,j} of G1 and an edge d = {a,b} of G2 (the correction blocks of L cancel every other
//! term). So K x is evaluated in O(n1 n2 + m1 m2) from the edge lists and K is never formed;
//! [`Affinity::dense_eq2`] builds it literally from Eq. 2 for verification.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::graph::EmbodimentGraph;
use crate::se3::PoseMetric;

/// Hyperparameters of Eq. 3.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AffinityConfig {
    /// sigma^v (m^2): width of the node affinity. Default 0.05.
    pub sigma_v: f64,
    /// sigma^e (m^2): width of the edge (link length) affinity. Default 0.002.
    pub sigma_e: f64,
    /// w_v: weight of the squared pose distance d^v. Default 1.0.
    pub w_v: f64,
    /// w_s (m^2): weight of the squared degree difference d^s. Default 0.005.
    pub w_s: f64,
}

impl Default for AffinityConfig {
    fn default() -> Self {
        Self {
            sigma_v: 0.05,
            sigma_e: 0.002,
            w_v: 1.0,
            w_s: 0.005,
        }
    }
}

/// K^v, K^e and the two edge lists: everything needed to evaluate the QAP of Eq. 1.
/// Assignments are row-major `n1 x n2` arrays (row = node of graph 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Affinity {
    pub(crate) n1: usize,
    pub(crate) n2: usize,
    /// K^v, row-major n1 x n2.
    pub(crate) kv: Vec<f64>,
    /// K^e, row-major m1 x m2.
    pub(crate) ke: Vec<f64>,
    pub(crate) edges1: Vec<[usize; 2]>,
    pub(crate) edges2: Vec<[usize; 2]>,
    /// Graph 1 adjacency in CSR form: neighbours of node i are `adj1[adj1_start[i]..adj1_start[i+1]]`
    /// as (node, edge).
    pub(crate) adj1_start: Vec<usize>,
    pub(crate) adj1: Vec<(usize, usize)>,
    /// Graph 2 edge lookup, n2 x n2: the edge joining a and b, or `NO_EDGE`.
    pub(crate) edge2_of: Vec<u32>,
    /// Graph 2 adjacency in CSR form, as for graph 1.
    pub(crate) adj2_start: Vec<usize>,
    pub(crate) adj2: Vec<(usize, usize)>,
}

pub(crate) const NO_EDGE: u32 = u32::MAX;

/// Affinities exp(-x) with x > CUTOFF are below 1e-21 of the largest entry and stored as 0, which
/// lets the loops skip the rotation angle and the exponential for far-apart nodes.
const CUTOFF: f64 = 50.0;

/// acos(x) for x in [0, 1] to within 2e-8 rad (Abramowitz and Stegun 4.4.46): several times
/// cheaper than libm's, and far below the resolution of the Gaussian affinity.
#[inline]
fn acos_unit(x: f64) -> f64 {
    const C: [f64; 8] = [
        1.5707963050,
        -0.2145988016,
        0.0889789874,
        -0.0501743046,
        0.0308918810,
        -0.0170881256,
        0.0066700901,
        -0.0012624911,
    ];
    // Plain Horner: `mul_add` becomes a library call on targets built without FMA.
    let p = ((((((C[7] * x + C[6]) * x + C[5]) * x + C[4]) * x + C[3]) * x + C[2]) * x + C[1]) * x
        + C[0];
    (1.0 - x).sqrt() * p
}

fn csr(n: usize, edges: &[[usize; 2]]) -> (Vec<usize>, Vec<(usize, usize)>) {
    let mut start = vec![0usize; n + 1];
    for &[i, j] in edges {
        start[i + 1] += 1;
        start[j + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut adj = vec![(0, 0); 2 * edges.len()];
    for (c, &[i, j]) in edges.iter().enumerate() {
        adj[fill[i]] = (j, c);
        fill[i] += 1;
        adj[fill[j]] = (i, c);
        fill[j] += 1;
    }
    (start, adj)
}

impl Affinity {
    /// Eq. 3 for two graphs under the given hyperparameters and node metric.
    pub fn new(
        g1: &EmbodimentGraph,
        g2: &EmbodimentGraph,
        cfg: &AffinityConfig,
        metric: &PoseMetric,
    ) -> Self {
        let (n1, n2) = (g1.len(), g2.len());
        let (t1, t2) = (&g1.topology, &g2.topology);
        let mut kv = vec![0.0; n1 * n2];
        let scale_v = cfg.w_v / cfg.sigma_v;
        for (i, row) in kv.chunks_exact_mut(n2.max(1)).enumerate().take(n1) {
            let (p1, q1) = (g1.poses[i].translation.vector, g1.poses[i].rotation.coords);
            let d1 = t1.degrees[i] as f64;
            for (a, k) in row.iter_mut().enumerate() {
                let ds = d1 - t2.degrees[a] as f64;
                let base = cfg.w_s * ds * ds / cfg.sigma_v;
                let t = metric.translation_weight * (g2.poses[a].translation.vector - p1).norm();
                if base + scale_v * t * t > CUTOFF {
                    continue;
                }
                // Angle from the quaternion dot product: cheaper than R1^T R2.
                let dot = q1.dot(&g2.poses[a].rotation.coords).abs().min(1.0);
                let dv = t + metric.rotation_weight * 2.0 * acos_unit(dot);
                let x = base + scale_v * dv * dv;
                if x <= CUTOFF {
                    *k = (-x).exp();
                }
            }
        }
        let len2: Vec<f64> = g2.edge_lengths().collect();
        let mut ke = Vec::with_capacity(t1.edges.len() * len2.len());
        for l1 in g1.edge_lengths() {
            ke.extend(len2.iter().map(|l2| {
                let x = (l1 - l2) * (l1 - l2) / cfg.sigma_e;
                if x > CUTOFF { 0.0 } else { (-x).exp() }
            }));
        }
        Self::from_parts(n1, n2, kv, ke, t1.edges.clone(), t2.edges.clone())
    }

    /// vec(X)^T K vec(X) of a discrete correspondence (expert node, learner node pairs) under
    /// Eq. 3, computing only the entries it touches: what [`Self::new`] and
    /// [`Self::objective_assignment`] give, at a fraction of the cost (the `limbs` method
    /// reports it so both methods compare on one scale).
    pub fn objective_of_pairs(
        g1: &EmbodimentGraph,
        g2: &EmbodimentGraph,
        cfg: &AffinityConfig,
        metric: &PoseMetric,
        pairs: &[(usize, usize)],
    ) -> f64 {
        let (t1, t2) = (&g1.topology, &g2.topology);
        let scale_v = cfg.w_v / cfg.sigma_v;
        let mut partner = vec![usize::MAX; g1.len()];
        let mut total = 0.0;
        for &(i, a) in pairs {
            partner[i] = a;
            let ds = t1.degrees[i] as f64 - t2.degrees[a] as f64;
            let base = cfg.w_s * ds * ds / cfg.sigma_v;
            let t = metric.translation_weight
                * (g2.poses[a].translation.vector - g1.poses[i].translation.vector).norm();
            if base + scale_v * t * t > CUTOFF {
                continue;
            }
            let dot = g1.poses[i]
                .rotation
                .coords
                .dot(&g2.poses[a].rotation.coords)
                .abs()
                .min(1.0);
            let dv = t + metric.rotation_weight * 2.0 * acos_unit(dot);
            let x = base + scale_v * dv * dv;
            if x <= CUTOFF {
                total += (-x).exp();
            }
        }
        let len = |g: &EmbodimentGraph, i: usize, j: usize| {
            (g.poses[i].translation.vector - g.poses[j].translation.vector).norm()
        };
        for &[i, j] in &t1.edges {
            let (a, b) = (partner[i], partner[j]);
            if a == usize::MAX || b == usize::MAX {
                continue;
            }
            if t2
                .edges
                .iter()
                .any(|&[c, d]| (c, d) == (a, b) || (c, d) == (b, a))
            {
                let dl = len(g1, i, j) - len(g2, a, b);
                let x = dl * dl / cfg.sigma_e;
                if x <= CUTOFF {
                    total += 2.0 * (-x).exp();
                }
            }
        }
        total
    }

    /// An affinity from given K^v (row-major n1 x n2), K^e (row-major m1 x m2) and edge lists.
    pub fn from_parts(
        n1: usize,
        n2: usize,
        kv: Vec<f64>,
        ke: Vec<f64>,
        edges1: Vec<[usize; 2]>,
        edges2: Vec<[usize; 2]>,
    ) -> Self {
        assert_eq!(kv.len(), n1 * n2, "K^v must be n1 x n2");
        assert_eq!(ke.len(), edges1.len() * edges2.len(), "K^e must be m1 x m2");
        let (adj1_start, adj1) = csr(n1, &edges1);
        let (adj2_start, adj2) = csr(n2, &edges2);
        let mut edge2_of = vec![NO_EDGE; n2 * n2];
        for (d, &[a, b]) in edges2.iter().enumerate() {
            edge2_of[a * n2 + b] = d as u32;
            edge2_of[b * n2 + a] = d as u32;
        }
        Self {
            n1,
            n2,
            kv,
            ke,
            edges1,
            edges2,
            adj1_start,
            adj1,
            edge2_of,
            adj2_start,
            adj2,
        }
    }

    /// Number of nodes of graph 1 (rows) and graph 2 (columns).
    pub fn shape(&self) -> (usize, usize) {
        (self.n1, self.n2)
    }
    /// K^v, row-major n1 x n2.
    pub fn node_affinity(&self) -> &[f64] {
        &self.kv
    }
    /// K^e, row-major m1 x m2.
    pub fn edge_affinity(&self) -> &[f64] {
        &self.ke
    }

    /// The same problem with the graphs' roles swapped (K^v and K^e transposed).
    pub fn transposed(&self) -> Self {
        let (m1, m2) = (self.edges1.len(), self.edges2.len());
        let mut kv = vec![0.0; self.kv.len()];
        for i in 0..self.n1 {
            for a in 0..self.n2 {
                kv[a * self.n1 + i] = self.kv[i * self.n2 + a];
            }
        }
        let mut ke = vec![0.0; self.ke.len()];
        for c in 0..m1 {
            for d in 0..m2 {
                ke[d * m1 + c] = self.ke[c * m2 + d];
            }
        }
        Self::from_parts(
            self.n2,
            self.n1,
            kv,
            ke,
            self.edges2.clone(),
            self.edges1.clone(),
        )
    }

    /// y = K x for a row-major n1 x n2 assignment x.
    pub fn product(&self, x: &[f64], y: &mut [f64]) {
        let n2 = self.n2;
        let m2 = self.edges2.len();
        for ((y, &k), &x) in y.iter_mut().zip(&self.kv).zip(x) {
            *y = k * x;
        }
        for (c, &[i, j]) in self.edges1.iter().enumerate() {
            let (ri, rj) = (i * n2, j * n2);
            for (&w, &[a, b]) in self.ke[c * m2..(c + 1) * m2].iter().zip(&self.edges2) {
                y[ri + a] += w * x[rj + b];
                y[rj + b] += w * x[ri + a];
                y[ri + b] += w * x[rj + a];
                y[rj + a] += w * x[ri + b];
            }
        }
    }

    /// y = K x for a discrete assignment: `cols[i]` is the column of row i, or `usize::MAX` for an
    /// unmatched row. Costs O(n1 n2 + sum of degrees) instead of O(m1 m2).
    pub fn product_assignment(&self, cols: &[usize], y: &mut [f64]) {
        let n2 = self.n2;
        let m2 = self.edges2.len();
        y.iter_mut().for_each(|v| *v = 0.0);
        for (i, &a) in cols.iter().enumerate() {
            if a != usize::MAX {
                y[i * n2 + a] = self.kv[i * n2 + a];
            }
        }
        // K[(i,a),(j,b)] x[j,b] with x[j, cols[j]] = 1: for each edge c = {i, j} of G1 and each
        // G2 edge d at cols[j], the other end of d gets K^e[c, d] in row i (and symmetrically).
        for (c, &[i, j]) in self.edges1.iter().enumerate() {
            for (from, to) in [(j, i), (i, j)] {
                let b = cols[from];
                if b == usize::MAX {
                    continue;
                }
                for &(a, d) in &self.adj2[self.adj2_start[b]..self.adj2_start[b + 1]] {
                    y[to * n2 + a] += self.ke[c * m2 + d];
                }
            }
        }
    }

    /// vec(X)^T K vec(X) for a row-major n1 x n2 assignment.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let mut y = vec![0.0; x.len()];
        self.product(x, &mut y);
        x.iter().zip(&y).map(|(a, b)| a * b).sum()
    }

    /// Objective of a discrete assignment (`cols[i]` as in [`Self::product_assignment`]).
    pub fn objective_assignment(&self, cols: &[usize]) -> f64 {
        let n2 = self.n2;
        let m2 = self.edges2.len();
        let mut total: f64 = cols
            .iter()
            .enumerate()
            .filter(|&(_, &a)| a != usize::MAX)
            .map(|(i, &a)| self.kv[i * n2 + a])
            .sum();
        for (c, &[i, j]) in self.edges1.iter().enumerate() {
            let (a, b) = (cols[i], cols[j]);
            if a != usize::MAX && b != usize::MAX {
                let d = self.edge2_of[a * n2 + b];
                if d != NO_EDGE {
                    total += 2.0 * self.ke[c * m2 + d as usize];
                }
            }
        }
        total
    }

    /// K built literally from Eq. 2 in the column-major vec convention (index `a * n1 + i`).
    /// O((n1 n2)^2) memory: for tests and small graphs only.
    pub fn dense_eq2(&self) -> DMatrix<f64> {
        let (n1, n2, m1, m2) = (self.n1, self.n2, self.edges1.len(), self.edges2.len());
        let incidence = |n: usize, edges: &[[usize; 2]]| {
            let mut g = DMatrix::zeros(n, edges.len());
            for (k, &[i, j]) in edges.iter().enumerate() {
                g[(i, k)] = 1.0;
                g[(j, k)] = 1.0;
            }
            g
        };
        let (g1, g2) = (incidence(n1, &self.edges1), incidence(n2, &self.edges2));
        let h = |g: &DMatrix<f64>, n: usize| {
            let mut h = DMatrix::zeros(n, g.ncols() + n);
            h.view_mut((0, 0), (n, g.ncols())).copy_from(g);
            h.view_mut((0, g.ncols()), (n, n)).fill_with_identity();
            h
        };
        let (h1, h2) = (h(&g1, n1), h(&g2, n2));
        let ke = DMatrix::from_row_slice(m1, m2, &self.ke);
        let kv = DMatrix::from_row_slice(n1, n2, &self.kv);
        let mut l = DMatrix::zeros(m1 + n1, m2 + n2);
        l.view_mut((0, 0), (m1, m2)).copy_from(&ke);
        l.view_mut((0, m2), (m1, n2))
            .copy_from(&(-&ke * g2.transpose()));
        l.view_mut((m1, 0), (n1, m2)).copy_from(&(-&g1 * &ke));
        l.view_mut((m1, m2), (n1, n2))
            .copy_from(&(&g1 * &ke * g2.transpose() + kv));
        let hk = h2.kronecker(&h1);
        let vec_l = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(l.as_slice()));
        &hk * vec_l * hk.transpose()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn fast_acos_is_accurate_on_the_unit_interval() {
        for k in 0..=10_000 {
            let x = k as f64 / 10_000.0;
            assert!((super::acos_unit(x) - x.acos()).abs() < 3e-8, "x = {x}");
        }
    }
}
