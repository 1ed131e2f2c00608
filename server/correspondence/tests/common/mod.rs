//! Shared test fixtures: random geometric trees and their jittered, permuted copies.
#![allow(dead_code)]

use std::collections::BTreeSet;
use std::sync::Arc;

use kinecorr_correspondence::{EmbodimentGraph, GraphTopology};
use nalgebra::{Isometry3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

/// A random tree of `n` nodes: each node hangs 0.15 to 0.4 m from an earlier one.
pub fn random_tree(rng: &mut Pcg64, n: usize) -> EmbodimentGraph {
    kinecorr_correspondence::synthetic::random_tree(rng, n, 0.15..0.4)
}

/// The graph with node `perm[k]` of the result being node `k` of `g`, each position jittered by
/// up to `jitter` metres per axis.
pub fn permuted(
    rng: &mut Pcg64,
    g: &EmbodimentGraph,
    perm: &[usize],
    jitter: f64,
) -> EmbodimentGraph {
    let n = g.len();
    let mut poses = vec![Isometry3::identity(); n];
    let mut names = vec![String::new(); n];
    for k in 0..n {
        let mut p = g.poses[k];
        if jitter > 0.0 {
            p.translation.vector += Vector3::new(
                rng.random_range(-jitter..jitter),
                rng.random_range(-jitter..jitter),
                rng.random_range(-jitter..jitter),
            );
        }
        poses[perm[k]] = p;
        names[perm[k]] = g.topology.names[k].clone();
    }
    let edges = g
        .topology
        .edges
        .iter()
        .map(|&[i, j]| [perm[i], perm[j]])
        .collect();
    EmbodimentGraph::new(Arc::new(GraphTopology::new(names, edges).unwrap()), poses)
}

/// A random permutation of 0..n.
pub fn permutation(rng: &mut Pcg64, n: usize) -> Vec<usize> {
    kinecorr_correspondence::synthetic::permutation(rng, n)
}

/// The graph without its last `k` nodes that are leaves (a smaller, inexact partner).
pub fn without_leaves(g: &EmbodimentGraph, k: usize) -> EmbodimentGraph {
    let n = g.len();
    let mut keep = vec![true; n];
    let mut removed = 0;
    for i in (1..n).rev() {
        if removed == k {
            break;
        }
        let leaf = g
            .topology
            .edges
            .iter()
            .filter(|e| keep[e[0]] && keep[e[1]] && (e[0] == i || e[1] == i))
            .count()
            == 1;
        if keep[i] && leaf {
            keep[i] = false;
            removed += 1;
        }
    }
    let index: Vec<usize> = keep
        .iter()
        .scan(0, |c, &k| {
            let v = *c;
            if k {
                *c += 1;
            }
            Some(v)
        })
        .collect();
    let names = (0..n)
        .filter(|&i| keep[i])
        .map(|i| g.topology.names[i].clone())
        .collect();
    let poses = (0..n).filter(|&i| keep[i]).map(|i| g.poses[i]).collect();
    let edges = g
        .topology
        .edges
        .iter()
        .filter(|e| keep[e[0]] && keep[e[1]])
        .map(|e| [index[e[0]], index[e[1]]])
        .collect();
    EmbodimentGraph::new(Arc::new(GraphTopology::new(names, edges).unwrap()), poses)
}

/// The pairs by node name (expert, learner), to compare answers across renamed or rebuilt graphs.
pub fn named(
    e: &EmbodimentGraph,
    l: &EmbodimentGraph,
    pairs: &[(usize, usize)],
) -> BTreeSet<(String, String)> {
    pairs
        .iter()
        .map(|&(i, a)| (e.topology.names[i].clone(), l.topology.names[a].clone()))
        .collect()
}
