//! Two graphs in, X* and d_C out: the affinity, the solve and the divergence in one call.

use crate::config::CorrespondenceConfig;
use crate::divergence::Correspondence;
use crate::graph::EmbodimentGraph;
use crate::solver::Solver;

/// The outcome of matching an expert graph to a learner graph.
#[derive(Clone, Debug, PartialEq)]
pub struct MatchResult {
    /// X*.
    pub correspondence: Correspondence,
    /// d^v of each matched pair, in the order of `correspondence.pairs`.
    pub distances: Vec<f64>,
    /// The QAP objective vec(X*)^T K vec(X*).
    pub objective: f64,
    /// d_C = tr(X* D^T).
    pub d_c: f64,
    /// IPFP iterations spent over all starts.
    pub iterations: usize,
}

/// Matches graphs under one configuration, reusing its buffers across calls.
#[derive(Clone, Debug)]
pub struct Matcher {
    config: CorrespondenceConfig,
    solver: Solver,
}

impl Matcher {
    /// A matcher for a (validated) configuration.
    pub fn new(config: CorrespondenceConfig) -> Self {
        let solver = Solver::new(config.solver.clone());
        Self { config, solver }
    }

    /// The configuration in use.
    pub fn config(&self) -> &CorrespondenceConfig {
        &self.config
    }

    /// Solves X* between `expert` (graph 1) and `learner` (graph 2) and evaluates d_C.
    pub fn solve(&mut self, expert: &EmbodimentGraph, learner: &EmbodimentGraph) -> MatchResult {
        let m = self.solver.solve_graphs(
            expert,
            learner,
            &self.config.affinity,
            &self.config.distance,
        );
        let correspondence = Correspondence::from_matching(&m, learner.len());
        let metric = &self.config.distance;
        let distances: Vec<f64> = correspondence
            .pairs
            .iter()
            .map(|&(i, a)| metric.distance(&expert.poses[i], &learner.poses[a]))
            .collect();
        let d_c = distances.iter().sum();
        MatchResult {
            correspondence,
            distances,
            objective: m.objective,
            d_c,
            iterations: m.iterations,
        }
    }
}
