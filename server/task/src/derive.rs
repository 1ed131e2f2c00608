//! What a humanoid's task needs that its URDF does not state, derived from the URDF and its
//! graph when no config names it (`kinecorr robot inspect URDF` prints it and why): the legs and
//! feet (the body plan), the standing rest pose, the pelvis height with the soles on the ground,
//! the fall height, the links that touch the ground and the PD gains. A config key given
//! overrides its derived value ([`layer`]); the gains and the rest pose are tables, replaced
//! whole.
//!
//! The rules, each stated once here:
//! - Legs: the body plan's two legs (`limbs::body_plan`, which reads no names). On each, the
//!   knee is the joint whose range folds one way (`GraphTopology::folds`) about the body's
//!   lateral axis; the hip pitch is the nearest joint above it, the ankle pitch the nearest below
//!   it, whose axes are parallel to the knee's. The feet are the ankle pitch's link and every
//!   link below it; those with collision shapes touch the ground.
//! - Rest pose: the knees bent by [`KNEE_BEND`] the way they fold, the hip and ankle pitch
//!   sharing the bend so each sole keeps its zero-pose orientation (level, as URDFs are drawn),
//!   the share chosen so the whole-body centre of mass stands over the feet's (bisection).
//! - Pelvis height: the root's height at which the feet's lowest collision point is at z = 0.
//!   Fall height: [`FALL_FRACTION`] of it.
//! - Gains: kp = effort limit / [`SATURATION`] (the PD asks for the joint's full effort at that
//!   error), and for a leg joint at least [`STANCE_MARGIN`] x the m g l it holds in double
//!   stance and its rest torque / [`MAX_SAG`] (`stance_stiffness`), so the rest pose stands under
//!   the PD alone; kd = kp x [`DAMPING_TIME`], what the implicit spring damps at the shipped
//!   20 ms step (at a finer step it is applied explicitly). On H1: elbow 18, hip yaw 200, ankle
//!   753, knee 1431 N m/rad, where its shipped RL config (which does not hold the rest pose 2 s
//!   without a policy) has 100, 150, 40 and 200.

use std::collections::BTreeMap;

use kinecorr_correspondence::kinematics::{JointKind, urdf_pose};
use kinecorr_correspondence::{
    Configuration, Embodiment, ForwardKinematics, GraphConfig, KinematicModel, body_frame, limbs,
};
use kinecorr_sim::Gains;
use nalgebra::{Isometry3, Vector3};

use crate::error::{Result, argument};

mod config_text;
pub use config_text::layer;

/// The knee bend of the rest pose, radians (JVRC-1's shipped pose bends 0.6, H1's 0.8).
pub const KNEE_BEND: f64 = 0.6;
/// The joint error (rad) at which the derived PD asks for the joint's full effort.
pub const SATURATION: f64 = 1.0;
/// kd = kp x this, seconds.
pub const DAMPING_TIME: f64 = 0.02;
/// The fall height as a fraction of the standing pelvis height (H1: 0.6 of 0.98 m shipped,
/// JVRC-1: 0.5 of 0.83 m).
pub const FALL_FRACTION: f64 = 0.6;
/// A leg joint's stiffness is at least this many times the gravity stiffness it holds in
/// double stance (`stance_stiffness`), so the rest pose stands under the PD alone.
pub const STANCE_MARGIN: f64 = 3.0;
/// A leg joint's stiffness holds the rest pose's weight within this error, radians.
pub const MAX_SAG: f64 = 0.02;
/// Axes whose directions' cosine is at least this are parallel (pitch joints of one leg).
const PARALLEL: f64 = 0.9;

/// One leg as derived.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// The leg's moving joints, hip to foot.
    pub joints: Vec<String>,
    /// Hip pitch, knee and ankle pitch.
    pub hip: String,
    /// The joint that folds the shin.
    pub knee: String,
    /// The joint that levels the foot.
    pub ankle: String,
    /// The foot's links that have collision shapes (they touch the ground).
    pub feet: Vec<String>,
}

/// Everything derived, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Left and right leg (left: the body frame's +y).
    pub legs: [Leg; 2],
    /// PD gains per moving joint, by exact name.
    pub gains: BTreeMap<String, Gains>,
    /// The rest pose's joint values (others 0).
    pub rest: BTreeMap<String, f64>,
    /// The hip's share of the knee bend (the ankle takes the rest).
    pub hip_share: f64,
    /// The centre of mass ahead of the feet's at the rest pose, metres (0 when it stands over them).
    pub com_ahead: f64,
    /// The root link's height at rest with the soles on the ground, metres.
    pub base_height: f64,
    /// Fall height, metres.
    pub min_base_height: f64,
    /// The soles' largest tilt at the rest pose from their zero-pose orientation, radians.
    pub sole_tilt: f64,
}

fn derive_error(what: &str, message: String) -> crate::Error {
    argument(format!("derived {what}"), message)
}

/// A leg's joints by index, and the signs the rest pose needs.
struct LegJoints {
    /// Every moving joint, hip to foot.
    all: Vec<usize>,
    hip: usize,
    knee: usize,
    ankle: usize,
    /// The hip's and the ankle's axis along the knee's (+1) or against it (-1).
    hip_sign: f64,
    ankle_sign: f64,
    /// The knee's long side: +1 when it folds to positive angles.
    fold: f64,
}

/// Each link's mass and centre-of-mass frame (in the link frame), from the URDF's inertials.
type Masses = Vec<(f64, Isometry3<f64>)>;

/// Derives the task's robot facts from a model and the URDF it came from (collision meshes
/// resolved).
pub fn derive(model: &KinematicModel, urdf: &urdf_rs::Robot) -> Result<Derived> {
    let zero = model.zero_configuration();
    let graph = Embodiment::new(model.clone(), &GraphConfig::default())?.graph(&zero)?;
    let plan = limbs::body_plan(&graph).map_err(|e| {
        derive_error(
            "legs",
            format!(
                "{}: no two legs found ({}); a robot the task can stand up has two (write \
                 physics.gains, physics.ground_contact, calibration.robot_leg and \
                 calibration.robot_rest in its configs instead)",
                model.name(),
                e.0
            ),
        )
    })?;
    let lateral = body_frame::of_graph(&graph).rotation * Vector3::y();
    let mut fk = ForwardKinematics::new(model);
    fk.update(model, &zero);
    let zero_poses = fk.link_poses.clone();
    let mut legs = Vec::new();
    let mut joints = Vec::new();
    for (side, nodes) in ["left", "right"].into_iter().zip(&plan.legs) {
        let (leg, j) = find_leg(model, urdf, &graph, nodes, &lateral, &zero_poses, side)?;
        legs.push(leg);
        joints.push(j);
    }
    let legs: [Leg; 2] = legs.try_into().expect("two legs");
    let masses: Masses = model
        .links()
        .iter()
        .map(|l| {
            urdf.links
                .iter()
                .find(|u| u.name == l.name)
                .map_or((0.0, Isometry3::identity()), |u| {
                    (u.inertial.mass.value, urdf_pose(&u.inertial.origin))
                })
        })
        .collect();
    let feet: Vec<usize> = legs
        .iter()
        .flat_map(|l| &l.feet)
        .filter_map(|n| model.links().iter().position(|l| &l.name == n))
        .collect();
    let forward = lateral.cross(&Vector3::z());
    let (rest_pose, hip_share, com_ahead) = rest_pose(model, &joints, &masses, &feet, &forward)?;
    let mut rest = BTreeMap::new();
    for leg in &joints {
        for j in [leg.hip, leg.knee, leg.ankle] {
            let joint = &model.joints()[j];
            let v = rest_pose.q[joint.q_offset];
            if let Some(l) = joint.limits
                && !(l.lower..=l.upper).contains(&v)
            {
                return Err(derive_error(
                    "rest pose",
                    format!(
                        "{} = {v:.3} rad is outside its range [{}, {}]; write \
                         calibration.robot_rest in the retarget config",
                        joint.name, l.lower, l.upper
                    ),
                ));
            }
            // Rounded, so what `kinecorr robot inspect` prints is what is served.
            rest.insert(joint.name.clone(), round(v, 4));
        }
    }
    fk.update(model, &rest_pose);
    let (base_height, sole_tilt) = soles(model, urdf, &fk.link_poses, &zero_poses, &feet)?;
    let stance = stance_stiffness(model, &masses, &fk.link_poses, &joints);
    Ok(Derived {
        legs,
        gains: gains(model, &stance)?,
        rest,
        hip_share,
        com_ahead,
        base_height: round(base_height, 4),
        min_base_height: round(FALL_FRACTION * base_height, 4),
        sole_tilt,
    })
}

/// A joint's axis in world coordinates at `poses` (None unless it turns).
fn world_axis(model: &KinematicModel, j: usize, poses: &[Isometry3<f64>]) -> Option<Vector3<f64>> {
    let joint = &model.joints()[j];
    match &joint.kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
            Some(poses[joint.child].rotation * axis.into_inner())
        }
        _ => None,
    }
}

/// One leg of the body plan (`nodes`): its knee, hip and ankle pitch, and its feet.
fn find_leg(
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    graph: &kinecorr_correspondence::EmbodimentGraph,
    nodes: &[usize],
    lateral: &Vector3<f64>,
    poses: &[Isometry3<f64>],
    side: &str,
) -> Result<(Leg, LegJoints)> {
    let (names, folds) = (&graph.topology.names, &graph.topology.folds);
    let joints: Vec<(usize, usize)> = nodes
        .iter()
        .filter_map(|&n| model.joint_index(&names[n]).ok().map(|j| (n, j)))
        .filter(|&(_, j)| model.joints()[j].kind.dof() == 1)
        .collect();
    let name = |j: usize| model.joints()[j].name.clone();
    let list = joints
        .iter()
        .map(|&(_, j)| name(j))
        .collect::<Vec<_>>()
        .join(", ");
    let axis = |j: usize| world_axis(model, j, poses);
    let knee = joints
        .iter()
        .position(|&(n, j)| {
            folds[n].is_some() && axis(j).is_some_and(|a| a.dot(lateral).abs() >= PARALLEL)
        })
        .ok_or_else(|| {
            derive_error(
                "knee",
                format!(
                    "{side} leg ({list}): no joint folds one way about the lateral axis (a knee \
                     with a one-sided range); write calibration.robot_rest in the retarget config"
                ),
            )
        })?;
    let k = joints[knee].1;
    let ak = axis(k).expect("a knee turns");
    let parallel =
        |&&(_, j): &&(usize, usize)| axis(j).is_some_and(|a| a.dot(&ak).abs() >= PARALLEL);
    let hip = joints[..knee].iter().rev().find(parallel).map(|p| p.1);
    let ankle = joints[knee + 1..].iter().find(parallel).map(|p| p.1);
    let (Some(hip), Some(ankle)) = (hip, ankle) else {
        return Err(derive_error(
            "leg",
            format!(
                "{side} leg ({list}): no {} joint whose axis is parallel to the knee's {}; write \
                 calibration.robot_rest in the retarget config",
                if hip.is_none() { "hip" } else { "ankle" },
                name(k)
            ),
        ));
    };
    // The foot: the ankle pitch's link and everything below it; what has shapes stands.
    let foot = model.joints()[ankle].child;
    let feet: Vec<String> = model
        .links()
        .iter()
        .enumerate()
        .filter(|&(l, link)| {
            model.is_below(l, foot)
                && urdf
                    .links
                    .iter()
                    .any(|u| u.name == link.name && !u.collision.is_empty())
        })
        .map(|(_, link)| link.name.clone())
        .collect();
    if feet.is_empty() {
        return Err(derive_error(
            "ground contact",
            format!(
                "{side} foot (the links from {:?} down): no collision shapes to stand on; add \
                 collision geometry to the foot or name physics.ground_contact",
                model.links()[foot].name
            ),
        ));
    }
    let sign = |j: usize| axis(j).expect("a pitch joint turns").dot(&ak).signum();
    let fold = model.joints()[k]
        .limits
        .map_or(1.0, |l| (l.lower + l.upper).signum());
    let leg = Leg {
        joints: joints.iter().map(|&(_, j)| name(j)).collect(),
        hip: name(hip),
        knee: name(k),
        ankle: name(ankle),
        feet,
    };
    let indices = LegJoints {
        all: joints.iter().map(|&(_, j)| j).collect(),
        hip,
        knee: k,
        ankle,
        hip_sign: sign(hip),
        ankle_sign: sign(ankle),
        fold,
    };
    Ok((leg, indices))
}

/// The rest pose, the hip's share of the knee bend and how far the centre of mass then stands
/// ahead of the feet's. For a share t the thigh turns by t of the bend and the foot back by the
/// rest, so each sole keeps its orientation; t is bisected so the centre of mass stands over
/// the feet (or, where no share does, the nearest end).
fn rest_pose(
    model: &KinematicModel,
    legs: &[LegJoints],
    masses: &Masses,
    feet: &[usize],
    forward: &Vector3<f64>,
) -> Result<(Configuration, f64, f64)> {
    let pose_at = |t: f64| -> Result<Configuration> {
        let mut c = model.zero_configuration();
        for leg in legs {
            let k = leg.fold * KNEE_BEND;
            for (j, v) in [
                (leg.hip, -t * k * leg.hip_sign),
                (leg.knee, k),
                (leg.ankle, -(1.0 - t) * k * leg.ankle_sign),
            ] {
                model.set_joint(&mut c, &model.joints()[j].name, &[v])?;
            }
        }
        Ok(c)
    };
    let mut fk = ForwardKinematics::new(model);
    let mut ahead = |t: f64| -> Result<f64> {
        fk.update(model, &pose_at(t)?);
        let centre = |links: &mut dyn Iterator<Item = usize>| {
            let (mut m, mut x) = (0.0, Vector3::zeros());
            for l in links {
                let (ml, at) = masses[l];
                m += ml;
                x += ml * (fk.link_poses[l] * at).translation.vector;
            }
            x / m.max(1e-12)
        };
        let whole = centre(&mut (0..model.links().len()));
        let feet = centre(&mut feet.iter().copied());
        Ok((whole - feet).dot(forward))
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let (f_lo, f_hi) = (ahead(lo)?, ahead(hi)?);
    let share = if f_lo.signum() == f_hi.signum() {
        if f_lo.abs() <= f_hi.abs() { lo } else { hi }
    } else {
        for _ in 0..40 {
            let mid = (lo + hi) / 2.0;
            if ahead(mid)?.signum() == f_lo.signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (lo + hi) / 2.0
    };
    Ok((pose_at(share)?, share, ahead(share)?))
}

/// The pelvis height (the feet's lowest collision point brought to z = 0, the root at the
/// origin in `rest`) and the soles' largest tilt from their orientation at `zero`.
fn soles(
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    rest: &[Isometry3<f64>],
    zero: &[Isometry3<f64>],
    feet: &[usize],
) -> Result<(f64, f64)> {
    let mut lowest = f64::INFINITY;
    let mut tilt: f64 = 0.0;
    for &l in feet {
        let name = &model.links()[l].name;
        let link = urdf
            .links
            .iter()
            .find(|u| &u.name == name)
            .expect("a foot link is in the URDF");
        if let Some(z) = kinecorr_sim::lowest_point(link, &rest[l])
            .map_err(|e| derive_error("ground contact", e))?
        {
            lowest = lowest.min(z);
        }
        tilt = tilt.max(rest[l].rotation.angle_to(&zero[l].rotation));
    }
    if !(lowest.is_finite() && lowest < 0.0) {
        return Err(derive_error(
            "pelvis height",
            format!(
                "the feet's lowest point is {lowest:.3} m from the root at rest: the root must \
                 stand above its soles; write calibration.robot_base_height"
            ),
        ));
    }
    Ok((-lowest, tilt))
}

/// PD gains per moving joint: kp = effort / [`SATURATION`], at least `stance` where given,
/// kd = kp x [`DAMPING_TIME`]; rounded, so what is printed is what is served.
fn gains(model: &KinematicModel, stance: &BTreeMap<usize, f64>) -> Result<BTreeMap<String, Gains>> {
    let mut out = BTreeMap::new();
    for (j, joint) in model.joints().iter().enumerate() {
        if joint.kind.dof() == 0 {
            continue;
        }
        let effort = joint.limits.map_or(0.0, |l| l.effort);
        if !(effort.is_finite() && effort > 0.0) {
            return Err(derive_error(
                "gains",
                format!(
                    "joint {:?} has no effort limit in the URDF to derive its gains from; give \
                     it one (<limit effort=...>) or write physics.gains.{} in the task config",
                    joint.name, joint.name
                ),
            ));
        }
        let kp = round(
            (effort / SATURATION).max(stance.get(&j).copied().unwrap_or(0.0)),
            1,
        );
        out.insert(
            joint.name.clone(),
            Gains {
                kp,
                kd: round(kp * DAMPING_TIME, 3),
            },
        );
    }
    Ok(out)
}

/// `v` to `decimals` places, as the nearest double to the decimal written (so printed and
/// parsed back it is the same number).
fn round(v: f64, decimals: usize) -> f64 {
    format!("{v:.decimals$}")
        .parse()
        .expect("a formatted number parses")
}

/// The gravity stiffness each leg joint holds in double stance at the rest pose, N m/rad, by
/// joint index: what the body it carries (everything but both legs below that joint, shared by
/// the two legs) weighs times its centre of mass's distance from the joint's axis, the m g l of
/// an inverted pendulum hinged there. Joints with a vertical axis (hip yaw) hold none.
fn stance_stiffness(
    model: &KinematicModel,
    masses: &Masses,
    poses: &[Isometry3<f64>],
    legs: &[LegJoints],
) -> BTreeMap<usize, f64> {
    const G: f64 = 9.81;
    let com = |l: usize| (poses[l] * masses[l].1).translation.vector;
    let below = |j: usize| {
        let top = model.joints()[j].child;
        let (mut m, mut mc) = (0.0, Vector3::zeros());
        for l in 0..model.links().len() {
            if model.is_below(l, top) {
                m += masses[l].0;
                mc += masses[l].0 * com(l);
            }
        }
        (m, mc)
    };
    let (mut total, mut total_mc) = (0.0, Vector3::zeros());
    for l in 0..model.links().len() {
        total += masses[l].0;
        total_mc += masses[l].0 * com(l);
    }
    let mut out = BTreeMap::new();
    for (k, leg) in legs.iter().enumerate() {
        let other = &legs[1 - k].all;
        for (i, &j) in leg.all.iter().enumerate() {
            let joint = &model.joints()[j];
            let Some(axis) = world_axis(model, j, poses) else {
                continue;
            };
            let (m1, mc1) = below(j);
            let (m2, mc2) = other.get(i).map_or((m1, mc1), |&o| below(o));
            let carried = total - m1 - m2;
            if carried <= 0.0 {
                continue;
            }
            let c = (total_mc - mc1 - mc2) / carried;
            let r = c - poses[joint.child].translation.vector;
            let lever = (r - r.dot(&axis) * axis).norm();
            // Only the part of the lever that gravity turns about the axis: none about a
            // vertical one.
            let tilt = axis.cross(&Vector3::z()).norm();
            // The torque the joint holds at rest: the carried weight's moment about its axis.
            let torque = (carried / 2.0 * G * r.cross(&-Vector3::z()))
                .dot(&axis)
                .abs();
            out.insert(
                j,
                (STANCE_MARGIN * carried / 2.0 * G * lever * tilt).max(torque / MAX_SAG),
            );
        }
    }
    out
}
