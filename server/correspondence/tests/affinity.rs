//! The fast products agree with K built literally from Eq. 2, and K has the structure Eq. 2 implies.

mod common;

use kinecorr_correspondence::{Affinity, AffinityConfig, PoseMetric};
use nalgebra::DVector;
use rand::RngExt;

fn instances() -> Vec<(Affinity, u64)> {
    let mut out = Vec::new();
    for seed in 0..12u64 {
        let mut rng = common::rng(seed);
        let n1 = 3 + (seed as usize % 4);
        let g1 = common::random_tree(&mut rng, n1);
        let g2 = common::random_tree(&mut rng, n1 + (seed as usize % 3));
        let cfg = AffinityConfig {
            sigma_v: 0.05,
            sigma_e: 0.01,
            w_v: 1.0,
            w_s: 0.01,
        };
        out.push((Affinity::new(&g1, &g2, &cfg, &PoseMetric::default()), seed));
    }
    out
}

/// Row-major n1 x n2 -> column-major vec (index a * n1 + i), the paper's convention.
fn vec_col_major(x: &[f64], n1: usize, n2: usize) -> DVector<f64> {
    DVector::from_fn(n1 * n2, |k, _| x[(k % n1) * n2 + k / n1])
}

#[test]
fn product_matches_dense_eq2() {
    for (aff, seed) in instances() {
        let (n1, n2) = aff.shape();
        let k = aff.dense_eq2();
        let mut rng = common::rng(100 + seed);
        let x: Vec<f64> = (0..n1 * n2).map(|_| rng.random_range(0.0..1.0)).collect();
        let mut y = vec![0.0; n1 * n2];
        aff.product(&x, &mut y);
        let dense = &k * vec_col_major(&x, n1, n2);
        let fast = vec_col_major(&y, n1, n2);
        assert!((dense - fast).amax() < 1e-12, "seed {seed}");
        let obj_dense = vec_col_major(&x, n1, n2).dot(&(&k * vec_col_major(&x, n1, n2)));
        assert!(
            (obj_dense - aff.objective(&x)).abs() < 1e-10 * obj_dense.abs().max(1.0),
            "seed {seed}"
        );
    }
}

#[test]
fn discrete_product_and_objective_match_dense() {
    for (aff, seed) in instances() {
        let (n1, n2) = aff.shape();
        let k = aff.dense_eq2();
        let mut rng = common::rng(200 + seed);
        let perm = common::permutation(&mut rng, n2);
        let cols: Vec<usize> = perm[..n1].to_vec();
        let mut x = vec![0.0; n1 * n2];
        for (i, &a) in cols.iter().enumerate() {
            x[i * n2 + a] = 1.0;
        }
        let mut y = vec![0.0; n1 * n2];
        aff.product_assignment(&cols, &mut y);
        let dense = &k * vec_col_major(&x, n1, n2);
        assert!(
            (dense - vec_col_major(&y, n1, n2)).amax() < 1e-12,
            "seed {seed}"
        );
        let obj = vec_col_major(&x, n1, n2).dot(&(&k * vec_col_major(&x, n1, n2)));
        assert!(
            (obj - aff.objective_assignment(&cols)).abs() < 1e-10,
            "seed {seed}"
        );
    }
}

#[test]
fn dense_k_has_node_affinity_on_the_diagonal_and_edge_affinity_between_edge_pairs() {
    let (aff, _) = &instances()[3];
    let (n1, n2) = aff.shape();
    let k = aff.dense_eq2();
    assert_eq!(k.nrows(), n1 * n2);
    assert!((&k - k.transpose()).amax() < 1e-12, "K is symmetric");
    for i in 0..n1 {
        for a in 0..n2 {
            assert!((k[(a * n1 + i, a * n1 + i)] - aff.node_affinity()[i * n2 + a]).abs() < 1e-12);
        }
    }
    let nonzero_offdiag = (0..k.nrows())
        .flat_map(|r| (0..k.ncols()).map(move |c| (r, c)))
        .filter(|&(r, c)| r != c && k[(r, c)].abs() > 1e-14)
        .count();
    let (m1, m2) = (n1 - 1, n2 - 1); // trees
    assert_eq!(
        nonzero_offdiag,
        4 * m1 * m2,
        "each edge pair gives 4 entries (two orientations, symmetric)"
    );
}

#[test]
fn transposed_problem_has_the_same_objective() {
    for (aff, seed) in instances() {
        let (n1, n2) = aff.shape();
        let t = aff.transposed();
        let mut rng = common::rng(300 + seed);
        let x: Vec<f64> = (0..n1 * n2).map(|_| rng.random_range(0.0..1.0)).collect();
        let mut xt = vec![0.0; n1 * n2];
        for i in 0..n1 {
            for a in 0..n2 {
                xt[a * n1 + i] = x[i * n2 + a];
            }
        }
        assert!((aff.objective(&x) - t.objective(&xt)).abs() < 1e-10);
    }
}
