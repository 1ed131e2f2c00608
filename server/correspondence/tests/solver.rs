//! IPFP with restarts and local search: exact on graphs small enough to enumerate, recovers
//! permutations, respects the inexact constraints in both orientations.

mod common;

/// These tests are about the paper's QAP solver, not the humanoid default.
fn qap() -> CorrespondenceConfig {
    CorrespondenceConfig {
        method: kinecorr_correspondence::Method::Qap,
        ..Default::default()
    }
}

use kinecorr_correspondence::{
    Affinity, AffinityConfig, CorrespondenceConfig, Matcher, PoseMetric, Solver, SolverConfig,
};

/// The best objective over all injective maps from the smaller side into the larger.
fn brute_force(aff: &Affinity) -> f64 {
    let (n1, n2) = aff.shape();
    let (small, oriented) = if n1 <= n2 {
        (n1, aff.clone())
    } else {
        (n2, aff.transposed())
    };
    let nc = oriented.shape().1;
    fn rec(
        aff: &Affinity,
        r: usize,
        n: usize,
        nc: usize,
        cols: &mut Vec<usize>,
        used: &mut Vec<bool>,
        best: &mut f64,
    ) {
        if r == n {
            *best = best.max(aff.objective_assignment(cols));
            return;
        }
        for c in 0..nc {
            if !used[c] {
                used[c] = true;
                cols[r] = c;
                rec(aff, r + 1, n, nc, cols, used, best);
                used[c] = false;
            }
        }
    }
    let mut best = f64::NEG_INFINITY;
    rec(
        &oriented,
        0,
        small,
        nc,
        &mut vec![0; small],
        &mut vec![false; nc],
        &mut best,
    );
    best
}

fn check_constraints(m: &kinecorr_correspondence::Matching, n1: usize, n2: usize) {
    let matched: Vec<usize> = m.assignment.iter().flatten().copied().collect();
    assert_eq!(
        matched.len(),
        n1.min(n2),
        "the smaller graph is matched exactly once"
    );
    let mut unique = matched.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(
        unique.len(),
        matched.len(),
        "the larger graph is matched at most once"
    );
    assert!(matched.iter().all(|&a| a < n2));
}

#[test]
fn objective_equals_brute_force_optimum_on_small_graphs() {
    let cfg = AffinityConfig {
        sigma_v: 0.05,
        sigma_e: 0.01,
        w_v: 1.0,
        w_s: 0.01,
    };
    let mut shapes = [0usize; 3];
    for deep_moves in [false, true] {
        let mut solver = Solver::new(SolverConfig {
            deep_moves,
            ..SolverConfig::default()
        });
        for seed in 0..300u64 {
            let mut rng = common::rng(seed);
            let n = 4 + (seed as usize % 4); // 4..=7
            let g = common::random_tree(&mut rng, n);
            let perm = common::permutation(&mut rng, n);
            let jitter = [0.02, 0.05, 0.1][seed as usize % 3];
            let h = common::permuted(&mut rng, &g, &perm, jitter);
            // Exact sizes, expert smaller, expert larger.
            let h = match seed % 3 {
                0 => h,
                1 => common::without_leaves(&h, 1 + (seed as usize / 3) % 2),
                _ => h,
            };
            let (a, b) = if seed % 3 == 2 {
                (common::without_leaves(&g, 1), h)
            } else {
                (g, h)
            };
            for aff in [
                Affinity::new(&a, &b, &cfg, &PoseMetric::default()),
                Affinity::new(&b, &a, &cfg, &PoseMetric::default()),
            ] {
                let (n1, n2) = aff.shape();
                let m = solver.solve(&aff);
                check_constraints(&m, n1, n2);
                let best = brute_force(&aff);
                assert!(
                    m.objective >= best - 1e-9,
                    "seed {seed}: solver {} < optimum {best} ({n1}x{n2})",
                    m.objective
                );
                let cols: Vec<usize> = if n1 <= n2 {
                    m.assignment.iter().map(|a| a.unwrap()).collect()
                } else {
                    Vec::new()
                };
                if n1 <= n2 {
                    assert!(
                        (aff.objective_assignment(&cols) - m.objective).abs() < 1e-9,
                        "reported objective is the assignment's"
                    );
                }
                shapes[(n1.cmp(&n2) as i8 + 1) as usize] += 1;
            }
        }
    }
    // Every shape was met: expert smaller, equal and larger (the generator covers all three).
    assert!(shapes.iter().all(|&k| k > 0), "{shapes:?}");
}

#[test]
fn identical_graphs_match_by_identity_with_zero_divergence() {
    let mut matcher = Matcher::new(qap());
    for seed in 0..20u64 {
        let mut rng = common::rng(1000 + seed);
        let g = common::random_tree(&mut rng, 20);
        let r = matcher.solve(&g, &g).unwrap();
        let identity: Vec<(usize, usize)> = (0..20).map(|i| (i, i)).collect();
        assert_eq!(r.correspondence.pairs, identity, "seed {seed}");
        assert_eq!(r.d_c, 0.0);
    }
}

#[test]
fn any_permutation_of_node_order_is_recovered() {
    let mut matcher = Matcher::new(qap());
    for seed in 0..50u64 {
        let mut rng = common::rng(2000 + seed);
        let n = 8 + (seed as usize % 20);
        let g = common::random_tree(&mut rng, n);
        let perm = common::permutation(&mut rng, n);
        let h = common::permuted(&mut rng, &g, &perm, 0.0);
        let r = matcher.solve(&g, &h).unwrap();
        let expected: Vec<(usize, usize)> = (0..n).map(|i| (i, perm[i])).collect();
        assert_eq!(r.correspondence.pairs, expected, "seed {seed}, n {n}");
        assert!(r.d_c.abs() < 1e-12);
    }
}

#[test]
fn moving_the_learner_makes_the_divergence_positive() {
    let mut matcher = Matcher::new(qap());
    let mut rng = common::rng(7);
    let g = common::random_tree(&mut rng, 15);
    let mut moved = g.clone();
    moved.poses[4].translation.vector.x += 0.05;
    let r = matcher.solve(&g, &moved).unwrap();
    assert!(r.d_c > 0.04, "d_C = {}", r.d_c);
    assert!(r.distances.iter().all(|&d| d >= 0.0));
}

#[test]
fn both_orientations_give_the_same_correspondence() {
    let mut matcher = Matcher::new(qap());
    for seed in 0..30u64 {
        let mut rng = common::rng(3000 + seed);
        let g = common::random_tree(&mut rng, 18);
        let perm = common::permutation(&mut rng, 18);
        let h = common::without_leaves(&common::permuted(&mut rng, &g, &perm, 0.01), 3);
        let big_first = matcher.solve(&g, &h).unwrap();
        let small_first = matcher.solve(&h, &g).unwrap();
        assert_eq!(big_first.correspondence.pairs.len(), 15);
        let mut flipped: Vec<(usize, usize)> = small_first
            .correspondence
            .pairs
            .iter()
            .map(|&(a, b)| (b, a))
            .collect();
        flipped.sort();
        assert_eq!(big_first.correspondence.pairs, flipped, "seed {seed}");
        assert!((big_first.objective - small_first.objective).abs() < 1e-9);
    }
}
