//! Calibration (the paper's Sec. 3): scale the person to the robot, align both at rest, solve X*
//! once between the person's rest frame and the robot's rest pose, and keep it.

use std::collections::BTreeMap;

use kinecorr_correspondence::{
    Configuration, Correspondence, CorrespondenceConfig, Embodiment, EmbodimentGraph,
    ForwardKinematics, KinematicModel, MatchResult, Matcher, Placement,
};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};
use crate::motion::Motion;
use crate::quality::{PersonFeet, RobotFeet};

/// How the person is scaled to the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScaleRule {
    /// By the ratio of leg lengths (`robot_leg` over `human_leg`, summed along the chain). Default.
    #[default]
    LegLength,
    /// By `scale_factor`.
    Fixed,
}

/// How the scaled person is placed on the robot at rest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Alignment {
    /// Roots coincide horizontally; the person's lowest node meets the robot's lowest node, so both
    /// stand on the same ground. Default.
    #[default]
    Feet,
    /// Roots coincide in all three axes.
    Root,
}

/// Calibration settings. Defaults fit the DeepMimic humanoid and the project's H1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationConfig {
    /// Scaling rule. Default "leg_length".
    pub scale: ScaleRule,
    /// Where the person is placed for d_C (retargeting, rewards). Default "feet".
    pub align: Alignment,
    /// Where the person is placed while X* is solved. Default "root": the bodies superimposed at
    /// their centres, which pairs torso with torso even when the robot's pelvis sits higher above
    /// its hips than a person's.
    pub match_align: Alignment,
    /// The factor for `scale = "fixed"`. Default 1.0.
    pub scale_factor: f64,
    /// First and last joint of the person's leg chain. Default ["left_hip", "left_ankle"].
    pub human_leg: [String; 2],
    /// First and last joint of the robot's leg chain. Default ["left_hip_pitch_joint", "left_ankle_joint"].
    pub robot_leg: [String; 2],
    /// Height of the robot's base (root link) at rest, metres. Default 0.98 (H1 standing).
    pub robot_base_height: f64,
    /// Joint values of the robot's rest pose (others 0). Default: H1 standing (hip pitch -0.4,
    /// knee 0.8, ankle -0.4 on both legs).
    pub robot_rest: BTreeMap<String, f64>,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        let mut robot_rest = BTreeMap::new();
        for side in ["left", "right"] {
            robot_rest.insert(format!("{side}_hip_pitch_joint"), -0.4);
            robot_rest.insert(format!("{side}_knee_joint"), 0.8);
            robot_rest.insert(format!("{side}_ankle_joint"), -0.4);
        }
        Self {
            scale: ScaleRule::LegLength,
            align: Alignment::Feet,
            match_align: Alignment::Root,
            scale_factor: 1.0,
            human_leg: ["left_hip".into(), "left_ankle".into()],
            robot_leg: ["left_hip_pitch_joint".into(), "left_ankle_joint".into()],
            robot_base_height: 0.98,
            robot_rest,
        }
    }
}

/// The leg length of a humanoid graph by its body plan: per leg, its two longest bones (thigh
/// and shank, whatever the hip's and foot's extra nodes), averaged over both legs; None when the
/// graph is not a humanoid's.
pub fn plan_leg(g: &EmbodimentGraph) -> Option<f64> {
    let plan = kinecorr_correspondence::limbs::body_plan(g).ok()?;
    let at = |i: usize| g.poses[i].translation.vector;
    let lengths = plan.legs.iter().map(|leg| {
        let mut bones: Vec<f64> = std::iter::once(plan.pelvis)
            .chain(leg.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| (at(w[1]) - at(w[0])).norm())
            .collect();
        bones.sort_by(|a, b| b.total_cmp(a));
        bones.iter().take(2).sum::<f64>()
    });
    Some(lengths.sum::<f64>() / 2.0)
}

/// Length of the kinematic chain from joint `from` down to joint `to` (sum of joint offsets).
pub fn chain_length(model: &KinematicModel, from: &str, to: &str) -> Result<f64> {
    let start = model.joint_index(from)?;
    let mut j = model.joint_index(to)?;
    let mut length = 0.0;
    while j != start {
        let joint = &model.joints()[j];
        length += joint.origin.translation.vector.norm();
        j = model.links()[joint.parent].parent_joint.ok_or_else(|| {
            invalid(
                "calibration leg",
                format!(
                    "joint {to:?} does not hang below joint {from:?} in {}",
                    model.name()
                ),
            )
        })?;
    }
    Ok(length)
}

/// A person calibrated to a robot: how to place the person's nodes in the robot's world, and X*.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The person's embodiment (the motion's skeleton).
    pub human: Embodiment,
    /// The robot's embodiment.
    pub robot: Embodiment,
    /// Where the person's nodes go in the robot's world: the person-to-robot scale; the offset
    /// that puts the roots together at rest; the turn about the vertical that puts the clip's
    /// forward (its graph's, or its root's x where the graph cannot tell) onto the robot's when
    /// they differ by more than `TURN_MIN_DEG` (None otherwise: a clip facing the robot's way
    /// keeps its own heading to the bit); per node, the rotation that makes its rest orientation
    /// the identity (robot frames are identity at rest too), so d^v compares rotations relative
    /// to rest. No anchors.
    pub place: Placement,
    /// The robot's rest configuration.
    pub robot_rest: Configuration,
    /// X* and its rest-pose evaluation: the objective where X* was solved (`match_align`), d_C and
    /// per-pair distances where the person stands for d_C (`align`).
    pub rest_match: MatchResult,
    /// The correspondence settings used (d^v weights, graph rule).
    pub config: CorrespondenceConfig,
    /// What calibrating assumed (a leg found by the body plan, not named), for reports.
    pub notes: Vec<String>,
    /// The lowest height any of the person's nodes reaches over the calibrated clip, in the
    /// clip's own units (its ground): [`Self::for_clip`] puts every clip's on the same height.
    pub clip_ground: f64,
}

/// Clips whose forward differs from the robot's by at most this are not turned.
const TURN_MIN_DEG: f64 = 45.0;

/// The turn about the vertical that brings `person`'s forward onto `robot`'s (each as its body
/// frame reads it), when they differ by more than `TURN_MIN_DEG`.
fn heading_turn(person: &EmbodimentGraph, robot: &EmbodimentGraph) -> Option<UnitQuaternion<f64>> {
    let forward = |g: &EmbodimentGraph| {
        kinecorr_correspondence::body_frame::of_graph(g).rotation * Vector3::x()
    };
    let (p, r) = (forward(person), forward(robot));
    let yaw = (p.x * r.y - p.y * r.x).atan2(p.x * r.x + p.y * r.y);
    (yaw.abs().to_degrees() > TURN_MIN_DEG)
        .then(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw))
}

/// The lowest height any node of `human` reaches over `motion`'s frames (and its rest frame).
fn clip_ground(human: &Embodiment, motion: &Motion) -> Result<f64> {
    let mut low = f64::INFINITY;
    for c in std::iter::once(&motion.rest).chain(&motion.frames) {
        for p in &human.graph(c)?.poses {
            low = low.min(p.translation.vector.z);
        }
    }
    Ok(low)
}

/// The person-to-robot scale `cfg.scale` asks for: fixed, or the robot's leg over the person's
/// (the named hip-to-ankle chains, or the legs the body plan finds when the person's skeleton
/// has none of the named joints, said in `notes`).
fn scale(
    motion: &Motion,
    (robot, robot_body): (&KinematicModel, &Embodiment),
    raw_rest: &EmbodimentGraph,
    cfg: &CalibrationConfig,
    notes: &mut Vec<String>,
) -> Result<f64> {
    let named = cfg
        .human_leg
        .iter()
        .all(|j| motion.skeleton.joint_index(j).is_ok());
    Ok(match cfg.scale {
        ScaleRule::Fixed => cfg.scale_factor,
        // A skeleton that has none of the named joints (any BVH): the legs its body plan
        // finds, on both bodies alike.
        ScaleRule::LegLength if !named => {
            let robot_graph = robot_body.graph(&robot.zero_configuration())?;
            match (plan_leg(raw_rest), plan_leg(&robot_graph)) {
                (Some(person), Some(robot_leg)) if person > 0.0 => {
                    notes.push(format!(
                        "calibration.human_leg {:?} are not joints of {:?}: scaled by the legs \
                         the body plan finds (thigh and shank: person {person:.3}, robot \
                         {robot_leg:.3}); name the person's hip and ankle joints to set it",
                        cfg.human_leg,
                        motion.skeleton.name()
                    ));
                    robot_leg / person
                }
                _ => {
                    return Err(invalid(
                        "calibration.human_leg",
                        format!(
                            "{:?} are not joints of {:?}, and no legs were found in its \
                             graph (name the person's hip and ankle joints)",
                            cfg.human_leg,
                            motion.skeleton.name()
                        ),
                    ));
                }
            }
        }
        ScaleRule::LegLength => {
            let human = chain_length(&motion.skeleton, &cfg.human_leg[0], &cfg.human_leg[1])
                .map_err(|e| {
                    invalid(
                        "calibration.human_leg",
                        format!("{e} (name the person's hip and ankle joints)"),
                    )
                })?;
            let robot_leg =
                chain_length(robot, &cfg.robot_leg[0], &cfg.robot_leg[1]).map_err(|e| {
                    invalid(
                        "calibration.robot_leg",
                        format!("{e} (name the robot's hip and ankle joints)"),
                    )
                })?;
            if human <= 0.0 {
                return Err(invalid(
                    "calibration.human_leg",
                    format!("{:?} has length 0", cfg.human_leg),
                ));
            }
            robot_leg / human
        }
    })
}

impl Calibration {
    /// Calibrates `motion`'s person to `robot` (a URDF model).
    pub fn new(
        motion: &Motion,
        robot: KinematicModel,
        correspondence: &CorrespondenceConfig,
        cfg: &CalibrationConfig,
    ) -> Result<Self> {
        let human = Embodiment::new(motion.skeleton.clone(), correspondence.expert_graph())?;
        let robot_body = Embodiment::new(robot.clone(), correspondence.learner_graph())?;
        let raw_rest = human.graph(&motion.rest)?;
        let mut notes = Vec::new();
        let scale = scale(motion, (&robot, &robot_body), &raw_rest, cfg, &mut notes)?;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(invalid(
                "calibration scale",
                format!("{scale}: expected a finite value > 0"),
            ));
        }
        if !(cfg.robot_base_height.is_finite()) {
            return Err(invalid(
                "calibration.robot_base_height",
                "expected a finite number",
            ));
        }
        let mut robot_rest = robot.zero_configuration();
        robot_rest.base = Isometry3::translation(0.0, 0.0, cfg.robot_base_height);
        for (name, value) in &cfg.robot_rest {
            if !value.is_finite() {
                return Err(invalid(
                    format!("calibration.robot_rest.{name}"),
                    "expected a finite number",
                ));
            }
            robot.set_joint(&mut robot_rest, name, &[*value])?;
        }
        let robot = robot_body;
        let robot_low = robot
            .graph(&robot_rest)?
            .poses
            .iter()
            .map(|p| p.translation.vector.z)
            .fold(f64::INFINITY, f64::min);
        let person_low = raw_rest
            .poses
            .iter()
            .map(|p| p.translation.vector.z)
            .fold(f64::INFINITY, f64::min);
        let robot_base = robot_rest.base.translation.vector;
        let turn = heading_turn(&raw_rest, &robot.graph(&robot_rest)?);
        let turned = |v: Vector3<f64>| turn.map_or(v, |t| t * v);
        let offset_for = |align: Alignment| {
            let mut o = robot_base - turned(scale * motion.rest.base.translation.vector);
            if align == Alignment::Feet {
                o.z = robot_low - scale * person_low;
            }
            o
        };
        let offset = offset_for(cfg.match_align);
        let rest_alignment = raw_rest
            .poses
            .iter()
            .map(|p| turn.map_or(p.rotation, |t| t * p.rotation).inverse())
            .collect();
        let mut me = Self {
            human,
            robot,
            place: Placement {
                scale,
                offset,
                turn,
                alignment: rest_alignment,
                anchor: vec![],
            },
            robot_rest,
            rest_match: MatchResult::default(),
            config: correspondence.clone(),
            notes,
            clip_ground: 0.0,
        };
        me.clip_ground = clip_ground(&me.human, motion)?;
        let mut expert = me.expert_graph(&motion.rest)?;
        // Rotations relative to rest are the identity at rest; the root keeps the way the clip
        // turns it, which is where the matcher's convention looks for forward when the graph
        // cannot tell (a backflip's first frame stands straight, facing -x).
        expert.poses[0].rotation = turn.map_or(raw_rest.poses[0].rotation, |t| {
            t * raw_rest.poses[0].rotation
        });
        let learner = me.robot.graph(&me.robot_rest)?;
        me.rest_match = Matcher::new(correspondence.clone()).solve(&expert, &learner)?;
        // X* is fixed now; from here on the person stands where d_C is evaluated.
        me.place.offset = offset_for(cfg.align);
        let expert = me.expert_graph(&motion.rest)?;
        me.rest_match
            .evaluate(&correspondence.distance, &expert, &learner);
        Ok(me)
    }

    /// This calibration for another clip of the same skeleton (a motion library): X*, scale and
    /// the rest alignment stay this clip's, solved once at its rest pose; the horizontal
    /// placement follows `motion`'s first root position, so the person starts over the robot,
    /// and the height puts the lowest point `motion`'s person reaches where this clip's person's
    /// lowest point is: every clip on one ground, whatever its first frame's root height (until
    /// 2026-12-24 the calibrated clip's height served every clip). A crawl or a roll
    /// starts far from any rest pose: solving X* there would pair the wrong joints, which is why
    /// a library shares one calibration.
    pub fn for_clip(&self, motion: &Motion) -> Result<Self> {
        let (ours, theirs) = (self.human.model().joints(), motion.skeleton.joints());
        let same = ours.len() == theirs.len()
            && ours
                .iter()
                .zip(theirs)
                .all(|(a, b)| a.name == b.name && a.kind == b.kind && a.parent == b.parent);
        if !same {
            return Err(invalid(
                &motion.name,
                format!(
                    "its skeleton {:?} is not the calibrated one ({:?}, {} joints): clips served \
                     together share one calibration, so they need the same skeleton",
                    motion.skeleton.name(),
                    self.human.model().name(),
                    ours.len()
                ),
            ));
        }
        // The horizontal part of `Self::new`'s placement, for this clip's first root position.
        let root = self.place.scale * motion.rest.base.translation.vector;
        let placed =
            self.robot_rest.base.translation.vector - self.place.turn.map_or(root, |t| t * root);
        let mut me = self.clone();
        me.place.offset.x = placed.x;
        me.place.offset.y = placed.y;
        let ground = clip_ground(&self.human, motion)?;
        me.place.offset.z += self.place.scale * (self.clip_ground - ground);
        me.clip_ground = ground;
        Ok(me)
    }

    /// X*.
    pub fn correspondence(&self) -> &Correspondence {
        &self.rest_match.correspondence
    }

    /// The person's node poses for a skeleton configuration, placed in the robot's world
    /// (scaled, offset, rotations relative to rest). `fk` and `out` are reused buffers.
    pub fn expert_poses(
        &self,
        config: &Configuration,
        fk: &mut ForwardKinematics,
        out: &mut Vec<Isometry3<f64>>,
    ) {
        fk.update(self.human.model(), config);
        self.place
            .place(&fk.link_poses, self.human.node_links(), out);
    }

    /// The person's graph for a configuration, in the robot's world.
    pub fn expert_graph(&self, config: &Configuration) -> Result<EmbodimentGraph> {
        self.human.model().check_configuration(config)?;
        let mut fk = ForwardKinematics::new(self.human.model());
        let mut poses = Vec::new();
        self.expert_poses(config, &mut fk, &mut poses);
        Ok(EmbodimentGraph::new(self.human.topology().clone(), poses))
    }

    /// The feet the quality report compares (`quality`): the person's left and right foot (the
    /// ends of its body plan's legs) per frame of `people`, in the robot's world; and the robot's
    /// foot links on each side, those whose names contain one of `feet` (ignoring case) below
    /// each of its body plan's legs. Empty where a body has no legs to find.
    pub fn feet(
        &self,
        people: &[Configuration],
        feet: &[String],
    ) -> Result<(PersonFeet, RobotFeet)> {
        let mut person: PersonFeet = [Vec::new(), Vec::new()];
        if let Some(first) = people.first()
            && let Ok(plan) = kinecorr_correspondence::limbs::body_plan(&self.expert_graph(first)?)
        {
            let ends = [
                *plan.legs[0].last().unwrap_or(&0),
                *plan.legs[1].last().unwrap_or(&0),
            ];
            let mut fk = ForwardKinematics::new(self.human.model());
            let mut poses = Vec::new();
            for c in people {
                self.human.model().check_configuration(c)?;
                self.expert_poses(c, &mut fk, &mut poses);
                for side in 0..2 {
                    person[side].push(poses[ends[side]].translation.vector);
                }
            }
        }
        let mut robot: RobotFeet = [Vec::new(), Vec::new()];
        let model = self.robot.model();
        if let Ok(plan) =
            kinecorr_correspondence::limbs::body_plan(&self.robot.graph(&self.robot_rest)?)
        {
            for side in 0..2 {
                let Some(&hip) = plan.legs[side].first() else {
                    continue;
                };
                let top = self.robot.node_links()[hip];
                robot[side] = (0..model.links().len())
                    .filter(|&l| {
                        let name = model.links()[l].name.to_lowercase();
                        model.is_below(l, top)
                            && feet.iter().any(|p| name.contains(&p.to_lowercase()))
                    })
                    .collect();
            }
        }
        Ok((person, robot))
    }

    /// The foot contacts of the clip sampled as `people` at `rate_hz` (`crate::contact`): the
    /// person's feet planted by `rule`, the robot's feet as [`Self::feet`] finds them by the
    /// link-name patterns `feet`, measured by `shapes`.
    pub fn foot_contacts(
        &self,
        people: &[Configuration],
        rate_hz: f64,
        feet: &[String],
        shapes: std::sync::Arc<crate::plausibility::Shapes>,
        rule: &crate::quality::QualityConfig,
    ) -> Result<crate::contact::FootContacts> {
        let (person, robot) = self.feet(people, feet)?;
        let planted = crate::quality::planted_frames(&person, rate_hz, rule);
        Ok(crate::contact::FootContacts::new(
            self.robot.model(),
            &self.robot_rest,
            planted,
            robot,
            shapes,
        ))
    }

    /// Matched pairs as (person node name, robot node name).
    pub fn named_pairs(&self) -> Vec<(&str, &str)> {
        self.correspondence()
            .named_pairs(self.human.topology(), self.robot.topology())
    }
}
