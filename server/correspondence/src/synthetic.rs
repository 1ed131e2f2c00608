//! Synthetic embodiment graphs for tests and benchmarks: random geometric trees with a known
//! structure, so a matcher's answer can be checked against the truth.

use std::ops::Range;
use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

use crate::graph::{EmbodimentGraph, GraphTopology};

/// A random tree of `n` nodes named `n0, n1, ...`: node 0 at the origin, each later node hanging
/// from a random earlier one at a distance drawn from `lengths` in a random direction, its frame
/// turned by up to 0.3 rad about each axis.
pub fn random_tree(rng: &mut impl Rng, n: usize, lengths: Range<f64>) -> EmbodimentGraph {
    let mut poses = vec![Isometry3::identity()];
    let mut edges = Vec::with_capacity(n.saturating_sub(1));
    for i in 1..n {
        let parent = rng.random_range(0..i);
        let dir = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        let p = poses[parent].translation.vector + dir * rng.random_range(lengths.clone());
        let r = UnitQuaternion::from_euler_angles(
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
        );
        poses.push(Isometry3::from_parts(Translation3::from(p), r));
        edges.push([parent, i]);
    }
    let names = (0..n).map(|i| format!("n{i}")).collect();
    EmbodimentGraph::new(
        Arc::new(GraphTopology::new(names, edges).expect("tree edges are valid")),
        poses,
    )
}

/// A uniformly random permutation of `0..n` (Fisher-Yates).
pub fn permutation(rng: &mut impl Rng, n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        p.swap(i, rng.random_range(0..=i));
    }
    p
}
