//! A leader arm calibrated to a follower arm: scale, base placement, X* at the home poses, and
//! each matched node's rotation relative to home.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use kinecorr_correspondence::limbs::arm_chain;
use kinecorr_correspondence::{
    Configuration, Correspondence, CorrespondenceConfig, Embodiment, EmbodimentGraph,
    ForwardKinematics, KinematicModel, MatchResult, Matcher, Placement,
};

use crate::error::{Error, Result};

/// How the leader is scaled into the follower's world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScaleRule {
    /// The follower's base-to-tool arc length over the leader's (pose-independent).
    Reach,
    /// `scale_factor`.
    Fixed,
}

/// `[calibration]` of `configs/teleop.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationConfig {
    /// How the leader is scaled. Default "reach".
    pub scale: ScaleRule,
    /// The scale when `scale = "fixed"`.
    pub scale_factor: f64,
    /// The leader's home joint coordinates (its model's order); where X* is solved.
    pub leader_home: Vec<f64>,
    /// The follower's home joint coordinates; the follower starts here.
    pub follower_home: Vec<f64>,
    /// Where the leader's base sits in the follower's world, m (after scaling).
    pub leader_base: [f64; 3],
    /// Compare each matched node's position relative to home too (an offset per leader node
    /// that puts it on its partner at home): d_C is 0 with both arms at home, so a follower
    /// whose leader rests stays at home, and it imitates the leader's motion from there. false:
    /// absolute positions (the paper's d_C; the follower settles where the two shapes agree best).
    pub anchor_home: bool,
}

impl Default for CalibrationConfig {
    // The home poses as published (arms.md), not the constants they approximate.
    #[allow(clippy::approx_constant)]
    fn default() -> Self {
        Self {
            scale: ScaleRule::Reach,
            scale_factor: 1.0,
            // arms.md: the Panda's home (fingers 0.04 open), the UR10e's (tool down, in front).
            leader_home: vec![0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853, 0.04, 0.04],
            follower_home: vec![0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0],
            leader_base: [0.0; 3],
            anchor_home: true,
        }
    }
}

/// The calibrated pair.
#[derive(Clone, Debug)]
pub struct ArmCalibration {
    /// The leader's embodiment.
    pub leader: Embodiment,
    /// The follower's embodiment.
    pub follower: Embodiment,
    /// Where the leader's nodes go in the follower's world: the leader-to-follower scale, the
    /// leader's base position as the offset, no turn; per leader node, the rotation that makes
    /// its home orientation its partner's (identity for unmatched nodes), so d^v compares
    /// rotations relative to home, and the anchor added to its placed position (`anchor_home`;
    /// zeros otherwise).
    pub place: Placement,
    /// The leader's home configuration.
    pub leader_home: Configuration,
    /// The follower's home configuration.
    pub follower_home: Configuration,
    /// X* and its evaluation at home.
    pub rest_match: MatchResult,
}

fn configuration(model: &KinematicModel, q: &[f64], key: &str) -> Result<Configuration> {
    if q.len() != model.nq() {
        return Err(Error::config(
            key,
            format!(
                "{} values for {}'s {} joint coordinates ({})",
                q.len(),
                model.name(),
                model.nq(),
                model
                    .actuated_joints()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    if let Some(v) = q.iter().find(|v| !v.is_finite()) {
        return Err(Error::config(key, format!("{v}: expected finite values")));
    }
    let mut c = model.zero_configuration();
    c.q.copy_from_slice(q);
    Ok(c)
}

fn chain_arc(g: &EmbodimentGraph, side: &str) -> Result<f64> {
    let chain = arm_chain(g).map_err(|e| Error::config(side, e.0))?;
    Ok(chain
        .windows(2)
        .map(|w| (g.poses[w[1]].translation.vector - g.poses[w[0]].translation.vector).norm())
        .sum())
}

impl ArmCalibration {
    /// Calibrates `leader` to `follower` and solves X* at the home poses.
    pub fn new(
        leader: KinematicModel,
        follower: KinematicModel,
        correspondence: &CorrespondenceConfig,
        cfg: &CalibrationConfig,
    ) -> Result<Self> {
        let leader_home = configuration(&leader, &cfg.leader_home, "calibration.leader_home")?;
        let follower_home =
            configuration(&follower, &cfg.follower_home, "calibration.follower_home")?;
        let leader = Embodiment::new(leader, correspondence.expert_graph())?;
        let follower = Embodiment::new(follower, correspondence.learner_graph())?;
        let (lg, fg) = (leader.graph(&leader_home)?, follower.graph(&follower_home)?);
        let scale = match cfg.scale {
            ScaleRule::Fixed => cfg.scale_factor,
            ScaleRule::Reach => chain_arc(&fg, "follower")? / chain_arc(&lg, "leader")?.max(1e-9),
        };
        if !(scale.is_finite() && scale > 0.0) {
            return Err(Error::config(
                "calibration.scale_factor",
                format!("{scale}: expected a finite value > 0"),
            ));
        }
        let n = lg.len();
        let mut me = Self {
            leader,
            follower,
            place: Placement {
                scale,
                offset: Vector3::from(cfg.leader_base),
                turn: None,
                alignment: vec![UnitQuaternion::identity(); n],
                anchor: vec![Vector3::zeros(); n],
            },
            leader_home,
            follower_home,
            rest_match: MatchResult::default(),
        };
        let placed = me.expert_graph(&me.leader_home.q.clone())?;
        me.rest_match = Matcher::new(correspondence.clone()).solve(&placed, &fg)?;
        for &(i, a) in &me.rest_match.correspondence.pairs {
            me.place.alignment[i] = placed.poses[i].rotation.inverse() * fg.poses[a].rotation;
            if cfg.anchor_home {
                me.place.anchor[i] =
                    fg.poses[a].translation.vector - placed.poses[i].translation.vector;
            }
        }
        // With the alignment, d^v at home is the position part alone (0 when anchored).
        let placed = me.expert_graph(&me.leader_home.q.clone())?;
        me.rest_match
            .evaluate(&correspondence.distance, &placed, &fg);
        Ok(me)
    }

    /// X*.
    pub fn correspondence(&self) -> &Correspondence {
        &self.rest_match.correspondence
    }

    /// The leader's node poses at joint coordinates `q` in the follower's world (scaled about
    /// its base, placed at `offset`, rotations aligned to home). Reuses `fk` and `out`.
    pub fn expert_poses(
        &self,
        q: &[f64],
        config: &mut Configuration,
        fk: &mut ForwardKinematics,
        out: &mut Vec<Isometry3<f64>>,
    ) {
        config.q.copy_from_slice(q);
        fk.update(self.leader.model(), config);
        self.place
            .place(&fk.link_poses, self.leader.node_links(), out);
    }

    /// The leader's graph at `q` in the follower's world.
    pub fn expert_graph(&self, q: &[f64]) -> Result<EmbodimentGraph> {
        let mut config = self.leader_home.clone();
        let mut fk = ForwardKinematics::new(self.leader.model());
        let mut poses = Vec::new();
        self.expert_poses(q, &mut config, &mut fk, &mut poses);
        Ok(EmbodimentGraph::new(self.leader.topology().clone(), poses))
    }

    /// X* as (leader node, follower node) names.
    pub fn named_pairs(&self) -> Vec<(&str, &str)> {
        self.correspondence()
            .named_pairs(self.leader.topology(), self.follower.topology())
    }
}
