//! The correspondence divergence d_C = tr(X* D^T) of Eq. 4 and its gradient with respect to the
//! learner's configuration, with X* held fixed.

use nalgebra::{DMatrix, Isometry3};

use crate::graph::{Embodiment, GraphTopology};
use crate::kinematics::{Configuration, ForwardKinematics, LinkGradient};
use crate::se3::PoseMetric;
use crate::solver::Matching;

/// A fixed correspondence X*: pairs of (expert node, learner node).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Correspondence {
    /// Matched (expert node, learner node) pairs, in expert node order.
    pub pairs: Vec<(usize, usize)>,
    /// Number of expert nodes (rows of X*).
    pub n_expert: usize,
    /// Number of learner nodes (columns of X*).
    pub n_learner: usize,
}

impl Correspondence {
    /// X* from a matching of the expert (graph 1) to the learner (graph 2).
    pub fn from_matching(m: &Matching, n_learner: usize) -> Self {
        let pairs = m
            .assignment
            .iter()
            .enumerate()
            .filter_map(|(i, a)| a.map(|a| (i, a)))
            .collect();
        Self {
            pairs,
            n_expert: m.assignment.len(),
            n_learner,
        }
    }

    /// The pairs as (expert node name, learner node name).
    pub fn named_pairs<'a>(
        &self,
        expert: &'a GraphTopology,
        learner: &'a GraphTopology,
    ) -> Vec<(&'a str, &'a str)> {
        self.pairs
            .iter()
            .map(|&(i, a)| (expert.names[i].as_str(), learner.names[a].as_str()))
            .collect()
    }

    /// X* as a dense 0/1 matrix (expert rows, learner columns).
    pub fn matrix(&self) -> DMatrix<f64> {
        let mut x = DMatrix::zeros(self.n_expert, self.n_learner);
        for &(i, a) in &self.pairs {
            x[(i, a)] = 1.0;
        }
        x
    }

    /// d^v(T1_i, T2_a) of each matched pair, in the order of `pairs` (their sum is d_C).
    pub fn pair_distances(
        &self,
        metric: &PoseMetric,
        expert: &[Isometry3<f64>],
        learner: &[Isometry3<f64>],
    ) -> Vec<f64> {
        self.pairs
            .iter()
            .map(|&(i, a)| metric.distance(&expert[i], &learner[a]))
            .collect()
    }

    /// d_C = tr(X* D^T) = sum over matched pairs of d^v(T1_i, T2_a).
    pub fn divergence(
        &self,
        metric: &PoseMetric,
        expert: &[Isometry3<f64>],
        learner: &[Isometry3<f64>],
    ) -> f64 {
        self.pairs
            .iter()
            .map(|&(i, a)| metric.distance(&expert[i], &learner[a]))
            .sum()
    }

    /// d_C at the learner configuration `config` and its gradient, laid out as
    /// [`ForwardKinematics::backpropagate`] documents (6 base entries, then nq). Updates `fk`.
    pub fn divergence_and_gradient(
        &self,
        metric: &PoseMetric,
        expert: &[Isometry3<f64>],
        learner: &Embodiment,
        config: &Configuration,
        fk: &mut ForwardKinematics,
        gradient: &mut [f64],
    ) -> f64 {
        let model = learner.model();
        fk.update(model, config);
        let links = learner.node_links();
        let mut total = 0.0;
        fk.clear_gradients(model);
        for &(i, a) in &self.pairs {
            let (d, g) = metric.distance_and_gradient(&expert[i], &fk.link_poses[links[a]]);
            total += d;
            fk.add_gradient(
                links[a],
                LinkGradient {
                    linear: g.linear,
                    angular: g.angular,
                },
            );
        }
        fk.backpropagate(model, config, gradient);
        total
    }
}
