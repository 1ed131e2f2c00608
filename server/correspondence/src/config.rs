//! The matcher's configuration file (TOML, read through `kinecorr_config::TomlConfig`): every key
//! has a documented default (the shipped file's value), unknown keys and out-of-range values are
//! errors that name the key.

use kinecorr_config::{ConfigError, TomlConfig, non_negative, positive};
use serde::{Deserialize, Serialize};

use crate::affinity::AffinityConfig;
use crate::graph::GraphConfig;
use crate::limbs::LimbConfig;
use crate::se3::PoseMetric;
use crate::solver::SolverConfig;
use crate::tree_match::TreeConfig;

/// How X* is found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Humanoids chain by chain in a canonical pose, with slack ([`crate::limbs`]); any pair
    /// that is not two humanoids goes to the general tree matcher (`tree`). Default.
    #[default]
    Limbs,
    /// The general tree matcher for every pair ([`crate::tree_match`]): a top-down tree mapping
    /// with unmatched nodes on both sides, scored by geometry in each body's own frame.
    Tree,
    /// The paper's QAP on the rest poses (Eq. 1-3), solved by IPFP and local search.
    Qap,
}

/// Everything the correspondence solve depends on. See `configs/correspondence.toml`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CorrespondenceConfig {
    /// How X* is found.
    pub method: Method,
    /// Slack of the `limbs` method.
    pub limbs: LimbConfig,
    /// The general tree matcher.
    pub tree: TreeConfig,
    /// How models become graphs (both sides, unless a side has its own section below).
    pub graph: GraphConfig,
    /// Replaces `[graph]` for the expert when present.
    pub expert_graph: Option<GraphConfig>,
    /// Replaces `[graph]` for the learner when present (e.g. to exclude a robot's co-located joints).
    pub learner_graph: Option<GraphConfig>,
    /// The node distance d^v.
    pub distance: PoseMetric,
    /// Eq. 3 hyperparameters.
    pub affinity: AffinityConfig,
    /// IPFP and local search.
    pub solver: SolverConfig,
}

impl CorrespondenceConfig {
    /// The graph rule for the expert.
    pub fn expert_graph(&self) -> &GraphConfig {
        self.expert_graph.as_ref().unwrap_or(&self.graph)
    }
    /// The graph rule for the learner.
    pub fn learner_graph(&self) -> &GraphConfig {
        self.learner_graph.as_ref().unwrap_or(&self.graph)
    }
}

impl TomlConfig for CorrespondenceConfig {
    /// Checks value ranges; the message names the key.
    fn validate(&self) -> Result<(), ConfigError> {
        positive("affinity.sigma_v", self.affinity.sigma_v)?;
        positive("limbs.leg_slack", self.limbs.leg_slack)?;
        positive("limbs.arm_slack", self.limbs.arm_slack)?;
        positive("limbs.spine_slack", self.limbs.spine_slack)?;
        positive("limbs.head_slack", self.limbs.head_slack)?;
        positive("limbs.arm_chain_slack", self.limbs.arm_chain_slack)?;
        positive("limbs.interior_slacks", self.limbs.interior_slacks)?;
        non_negative("limbs.interior_weight", self.limbs.interior_weight)?;
        non_negative(
            "limbs.arm_chain_interior_weight",
            self.limbs.arm_chain_interior_weight,
        )?;
        positive("tree.slack", self.tree.slack)?;
        non_negative("tree.direction_weight", self.tree.direction_weight)?;
        non_negative("tree.arc_weight", self.tree.arc_weight)?;
        non_negative("tree.fold_weight", self.tree.fold_weight)?;
        positive("affinity.sigma_e", self.affinity.sigma_e)?;
        non_negative("affinity.w_v", self.affinity.w_v)?;
        non_negative("affinity.w_s", self.affinity.w_s)?;
        non_negative(
            "distance.translation_weight",
            self.distance.translation_weight,
        )?;
        non_negative("distance.rotation_weight", self.distance.rotation_weight)?;
        non_negative("distance.smoothing", self.distance.smoothing)?;
        for (key, g) in [
            ("graph", Some(&self.graph)),
            ("expert_graph", self.expert_graph.as_ref()),
            ("learner_graph", self.learner_graph.as_ref()),
        ] {
            if let Some(g) = g {
                non_negative(&format!("{key}.min_link_mass"), g.min_link_mass)?;
                non_negative(&format!("{key}.min_leaf_mass"), g.min_leaf_mass)?;
                non_negative(
                    &format!("{key}.min_attachment_fraction"),
                    g.min_attachment_fraction,
                )?;
                non_negative(&format!("{key}.min_end_fraction"), g.min_end_fraction)?;
            }
        }
        if self.distance.translation_weight == 0.0 && self.distance.rotation_weight == 0.0 {
            return Err(ConfigError::invalid(
                "distance.translation_weight and distance.rotation_weight are both 0: d^v would vanish",
            ));
        }
        if self.solver.max_iterations == 0 {
            return Err(ConfigError::invalid(
                "solver.max_iterations = 0: expected at least 1",
            ));
        }
        if self.solver.starts.is_empty() {
            return Err(ConfigError::invalid(
                "solver.starts is empty: expected at least one of \"node_affinity\", \"uniform\"",
            ));
        }
        Ok(())
    }
}
