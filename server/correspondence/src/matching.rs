//! Two graphs in, X* and d_C out: the affinity, the solve and the divergence in one call.

use crate::affinity::Affinity;
use crate::config::{CorrespondenceConfig, Method};
use crate::divergence::Correspondence;
use crate::error::{Error, Result};
use crate::graph::EmbodimentGraph;
use crate::limbs::{LimbMatch, arm_chain, match_arm_on_body, match_arms, match_limbs};
use crate::se3::PoseMetric;
use crate::solver::Solver;
use crate::tree_match::match_trees;

/// The outcome of matching an expert graph to a learner graph (its default: nothing matched,
/// a placeholder until X* is solved).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MatchResult {
    /// X*.
    pub correspondence: Correspondence,
    /// d^v of each matched pair, in the order of `correspondence.pairs`.
    pub distances: Vec<f64>,
    /// The QAP objective vec(X*)^T K vec(X*).
    pub objective: f64,
    /// d_C = tr(X* D^T).
    pub d_c: f64,
    /// IPFP iterations spent over all starts (0 for the `limbs` method).
    pub iterations: usize,
    /// The method that found X* (`limbs` falls back to `qap` for graphs that are not humanoids).
    pub method: Method,
    /// Why nodes stayed unmatched, or why the method fell back; for people, not for code.
    pub notes: Vec<String>,
    /// How sure the `limbs` method is, in [0, 1]: the smaller body's chain nodes' summed
    /// alignment margins over their number (1: every one has a partner at feature distance 0;
    /// below `LOW_CONFIDENCE` the notes warn). `None` for the QAP, which has no slack to
    /// measure against.
    pub confidence: Option<f64>,
}

/// Below this confidence the notes say the two bodies have too little in common to trust X*.
pub const LOW_CONFIDENCE: f64 = 0.5;

impl MatchResult {
    /// Sets `distances` and `d_c` for X* between `expert` and `learner` (the graphs it was
    /// solved on, or the same bodies placed anew, e.g. after a calibration moves one).
    pub fn evaluate(
        &mut self,
        metric: &PoseMetric,
        expert: &EmbodimentGraph,
        learner: &EmbodimentGraph,
    ) {
        self.distances = self
            .correspondence
            .pair_distances(metric, &expert.poses, &learner.poses);
        self.d_c = self.distances.iter().sum();
    }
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

    /// Solves X* between `expert` (graph 1) and `learner` (graph 2) and evaluates d_C; a graph
    /// with fewer than two nodes or with parts no link joins is an error naming what it holds.
    pub fn solve(
        &mut self,
        expert: &EmbodimentGraph,
        learner: &EmbodimentGraph,
    ) -> Result<MatchResult> {
        placeable("expert", expert)?;
        placeable("learner", learner)?;
        let mut notes = Vec::new();
        let mut confidence = None;
        let (correspondence, objective, iterations, method) = match self.config.method {
            Method::Limbs => match match_limbs(expert, learner, &self.config.limbs) {
                Ok(m) => {
                    notes.extend(unmatched_notes(&m, expert, learner));
                    confidence = Some(m.confidence);
                    self.of_pairs(expert, learner, m.pairs, Method::Limbs)
                }
                Err(e) => match match_arms(expert, learner, &self.config.limbs) {
                    Ok((pairs, c)) => {
                        confidence = Some(c);
                        notes.push(format!(
                            "serial arms: matched along the chains ({} pairs)",
                            pairs.len()
                        ));
                        self.of_pairs(expert, learner, pairs, Method::Limbs)
                    }
                    Err(_) => match match_arm_on_body(expert, learner, &self.config.limbs) {
                        Ok(m) => {
                            confidence = Some(m.confidence);
                            let body = if arm_chain(expert).is_ok() {
                                learner
                            } else {
                                expert
                            };
                            notes.push(format!(
                                "a serial arm against a body that carries one: matched along the chains with the body's arm from {} ({} pairs); the rest of the body unmatched",
                                body.topology.names[m.at],
                                m.pairs.len()
                            ));
                            self.of_pairs(expert, learner, m.pairs, Method::Limbs)
                        }
                        Err(_) => {
                            notes.push(format!("not two humanoids ({}): matched as trees", e.0));
                            self.solve_tree(expert, learner, &mut notes, &mut confidence)
                        }
                    },
                },
            },
            Method::Tree => self.solve_tree(expert, learner, &mut notes, &mut confidence),
            Method::Qap => self.solve_qap(expert, learner),
        };
        if let Some(c) = confidence.filter(|&c| c < LOW_CONFIDENCE) {
            notes.push(format!(
                "low confidence {c:.2} (below {LOW_CONFIDENCE}): the two bodies have little in common chain by chain; check the pairs and the unmatched nodes before using X*"
            ));
        }
        let mut result = MatchResult {
            correspondence,
            distances: Vec::new(),
            objective,
            d_c: 0.0,
            iterations,
            method,
            notes,
            confidence,
        };
        result.evaluate(&self.config.distance, expert, learner);
        Ok(result)
    }

    fn solve_tree(
        &self,
        expert: &EmbodimentGraph,
        learner: &EmbodimentGraph,
        notes: &mut Vec<String>,
        confidence: &mut Option<f64>,
    ) -> (Correspondence, f64, usize, Method) {
        let m = match_trees(expert, learner, &self.config.tree);
        for (side, frame) in ["expert", "learner"].iter().zip(&m.frames) {
            if let Some(n) = frame.note() {
                notes.push(format!("{side}: {n}"));
            }
        }
        if m.mirrored {
            notes.push(
                "the learner fits as the expert's mirror image (a left limb against a right one): matched mirrored".into(),
            );
        }
        for (side, g, first) in [("expert", expert, true), ("learner", learner, false)] {
            let matched: Vec<usize> = m
                .pairs
                .iter()
                .map(|p| if first { p.0 } else { p.1 })
                .collect();
            let far: Vec<&str> = (0..g.len())
                .filter(|i| !matched.contains(i))
                .map(|i| g.topology.names[i].as_str())
                .collect();
            if !far.is_empty() {
                notes.push(format!(
                    "{side}: no counterpart within the slack: {}",
                    far.join(", ")
                ));
            }
        }
        *confidence = Some(m.confidence);
        self.of_pairs(expert, learner, m.pairs, Method::Tree)
    }

    /// X* from the pairs a matcher without K found, with the paper's objective of those pairs
    /// under the same K (so every method reports on one scale), and no IPFP iteration.
    fn of_pairs(
        &self,
        expert: &EmbodimentGraph,
        learner: &EmbodimentGraph,
        pairs: Vec<(usize, usize)>,
        method: Method,
    ) -> (Correspondence, f64, usize, Method) {
        let objective = Affinity::objective_of_pairs(
            expert,
            learner,
            &self.config.affinity,
            &self.config.distance,
            &pairs,
        );
        let correspondence = Correspondence {
            pairs,
            n_expert: expert.len(),
            n_learner: learner.len(),
        };
        (correspondence, objective, 0, method)
    }

    fn solve_qap(
        &mut self,
        expert: &EmbodimentGraph,
        learner: &EmbodimentGraph,
    ) -> (Correspondence, f64, usize, Method) {
        let m = self.solver.solve_graphs(
            expert,
            learner,
            &self.config.affinity,
            &self.config.distance,
        );
        let correspondence = Correspondence::from_matching(&m, learner.len());
        (correspondence, m.objective, m.iterations, Method::Qap)
    }
}

/// Whether a graph can be matched at all: two nodes or more, all joined into one tree.
fn placeable(side: &'static str, g: &EmbodimentGraph) -> Result<()> {
    let n = g.len();
    let expected = "one connected tree of at least two nodes (joints joined by links)";
    if n < 2 {
        return Err(Error::Unmatchable {
            side,
            found: format!("{n} node{}", if n == 1 { " (its root alone)" } else { "s" }),
            expected,
        });
    }
    // Parts: union-find over the links.
    let mut part: Vec<usize> = (0..n).collect();
    fn find(part: &mut [usize], mut i: usize) -> usize {
        while part[i] != i {
            part[i] = part[part[i]];
            i = part[i];
        }
        i
    }
    for &[i, j] in &g.topology.edges {
        let (a, b) = (find(&mut part, i), find(&mut part, j));
        part[a.max(b)] = a.min(b);
    }
    let mut sizes = std::collections::BTreeMap::new();
    for i in 0..n {
        *sizes.entry(find(&mut part, i)).or_insert(0usize) += 1;
    }
    if sizes.len() > 1 {
        let apart: Vec<String> = sizes
            .iter()
            .skip(1)
            .map(|(&r, k)| format!("{k} node(s) from {:?}", g.topology.names[r]))
            .collect();
        return Err(Error::Unmatchable {
            side,
            found: format!(
                "{n} nodes in {} disconnected parts (no link joins {} to the root's part)",
                sizes.len(),
                apart.join(", ")
            ),
            expected,
        });
    }
    Ok(())
}

/// Which nodes of each side the limbs method left unmatched, and why, by name.
fn unmatched_notes(
    m: &LimbMatch,
    expert: &EmbodimentGraph,
    learner: &EmbodimentGraph,
) -> Vec<String> {
    let mut notes = Vec::new();
    for (side, frame) in ["expert", "learner"].iter().zip(&m.frames) {
        if let Some(n) = frame.note() {
            notes.push(format!("{side}: {n}"));
        }
    }
    for (side, plan, g, first) in [
        ("expert", &m.expert, expert, true),
        ("learner", &m.learner, learner, false),
    ] {
        let off = plan.off_chain(g.len());
        let matched: Vec<usize> = m
            .pairs
            .iter()
            .map(|p| if first { p.0 } else { p.1 })
            .collect();
        let names = |nodes: &mut dyn Iterator<Item = usize>| {
            nodes
                .map(|i| g.topology.names[i].as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let far = names(&mut (0..g.len()).filter(|i| !off.contains(i) && !matched.contains(i)));
        if !far.is_empty() {
            notes.push(format!(
                "{side}: no counterpart on the same chain within its slack: {far}"
            ));
        }
        let alone: Vec<usize> = off.into_iter().filter(|i| !matched.contains(i)).collect();
        if !alone.is_empty() {
            notes.push(format!(
                "{side}: on no limb chain and unmatched (side branches: fingers with no counterpart, sensor frames, toes past the foot, a second spine branch): {}",
                names(&mut alone.iter().copied())
            ));
        }
    }
    notes
}
