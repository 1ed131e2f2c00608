//! The follower: the RMP tree of a calibrated arm pair, integrated at the control rate.
//!
//! Tree (`RmpFlow` over the follower's q):
//! - correspondence RMP on q (Eq. 5), damping RMP on q;
//! - per joint: barriers on the distances to its lower and upper limits, a velocity limit;
//! - per link sphere: its centre (a 3-D task space), below it one barrier per obstacle;
//! - per pair of spheres on links that are not neighbours: a barrier on their gap.

use nalgebra::{DVector, Isometry3};

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel, PoseMetric};

use crate::calibration::ArmCalibration;
use crate::config::TeleopConfig;
use crate::error::{Error, Result};
use crate::flow::RmpFlow;
use crate::geometry::{LinkSphere, link_spheres};
use crate::ik::DlsIk;
use crate::leaves::{Context, CorrespondenceRmp, Damping, VelocityLimit};
use crate::maps::{ArmKinematics, Coordinate, Identity, LinkPoint, ObstacleDistance, SphereGap};

/// What one control cycle did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CycleReport {
    /// d_C between the leader and the follower after the cycle's integration input, m.
    pub d_c: f64,
    /// Joints whose integrated position or speed had to be clamped (the RMPs should make this
    /// never happen; counted so that it shows).
    pub clamped: usize,
}

/// A follower arm imitating a leader through X*.
pub struct Follower {
    /// The calibrated pair.
    pub calibration: ArmCalibration,
    flow: RmpFlow<Context>,
    ctx: Context,
    /// Joint positions, rad.
    pub q: Vec<f64>,
    /// Joint velocities, rad/s.
    pub qd: Vec<f64>,
    /// Position limits and speed limit per joint.
    pub limits: Vec<(f64, f64, f64)>,
    /// The spheres standing for the links.
    pub spheres: Vec<LinkSphere>,
    /// X*'s tool pair: (leader node, follower link) of the follower node matched last along
    /// its chain.
    pub tool: (usize, usize),
    leader_config: Configuration,
    leader_fk: ForwardKinematics,
    arm: ArmKinematics,
    metric: PoseMetric,
    follower_config: Configuration,
    follower_fk: ForwardKinematics,
    follower_poses: Vec<Isometry3<f64>>,
    dt: f64,
}

/// Links at most `skip` moving joints apart along the tree (they touch by design).
pub(crate) fn neighbours(model: &KinematicModel, a: usize, b: usize, skip: usize) -> bool {
    model.moving_joints_between(a, b) <= skip
}

impl Follower {
    /// Builds the follower of `cfg` from the two models and the follower's URDF (for its
    /// collision shapes).
    pub fn new(
        leader: KinematicModel,
        follower: KinematicModel,
        follower_urdf: &urdf_rs::Robot,
        cfg: &TeleopConfig,
    ) -> Result<Self> {
        cfg.validate()?;
        let calibration =
            ArmCalibration::new(leader, follower, &cfg.correspondence, &cfg.calibration)?;
        let model = calibration.follower.model().clone();
        let n = model.nq();
        let limits = joint_limits(&model)?;
        let base = Isometry3::identity();
        let arm = ArmKinematics::new(model.clone(), base);
        let r = &cfg.rmp;
        let mut flow = RmpFlow::new(n);
        flow.add(
            "correspondence",
            None,
            Box::new(Identity(n)),
            Some(Box::new(CorrespondenceRmp::new(
                calibration.follower.clone(),
                base,
                calibration.correspondence().clone(),
                cfg.correspondence.distance,
                r.correspondence,
            ))),
        );
        flow.add(
            "damping",
            None,
            Box::new(Identity(n)),
            Some(Box::new(Damping { ..r.damping })),
        );
        add_limit_rmps(&mut flow, &model, &limits, &r.joint_limit);
        let (spheres, unread) = link_spheres(&model, follower_urdf);
        if spheres.is_empty() && (r.self_collision.enabled || !cfg.obstacle.is_empty()) {
            let what = if unread.is_empty() {
                "no <collision> shape on any link".to_string()
            } else {
                format!(
                    "collision meshes that cannot be read on {}",
                    unread.join(", ")
                )
            };
            return Err(Error::config(
                "rmp.self_collision.enabled",
                format!(
                    "the follower has nothing to keep clear ({what}): the self-collision and obstacle RMPs need its links' shapes; give them <collision> shapes, or run without those RMPs (rmp.self_collision.enabled = false and no [[obstacle]])"
                ),
            ));
        }
        add_collision_rmps(&mut flow, &model, &spheres, cfg);
        let &(leader_tool, tool_node) = calibration
            .correspondence()
            .pairs
            .iter()
            .max_by_key(|p| p.1)
            .ok_or_else(|| Error::config("correspondence", "X* matched no pair"))?;
        let tool = (leader_tool, calibration.follower.node_links()[tool_node]);
        let q = calibration.follower_home.q.clone();
        let leader_config = calibration.leader_home.clone();
        let leader_fk = ForwardKinematics::new(calibration.leader.model());
        let follower_config = calibration.follower_home.clone();
        let follower_fk = ForwardKinematics::new(&model);
        let mut me = Self {
            metric: cfg.correspondence.distance,
            arm,
            follower_config,
            follower_fk,
            follower_poses: Vec::new(),
            flow,
            ctx: Context::default(),
            qd: vec![0.0; n],
            q,
            limits,
            spheres,
            tool,
            leader_config,
            leader_fk,
            dt: 1.0 / cfg.control.rate_hz,
            calibration,
        };
        let home = me.calibration.leader_home.q.clone();
        me.set_leader(Some(&home))?;
        Ok(me)
    }

    /// The RMP tree (node names say which RMP each is).
    pub fn flow(&self) -> &RmpFlow<Context> {
        &self.flow
    }
    /// Control period, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The leader's node poses in the follower's world, as last set.
    pub fn expert_poses(&self) -> &[Isometry3<f64>] {
        &self.ctx.expert
    }

    /// Checks a leader joint vector: the leader's joint count, finite values.
    pub fn check_leader(&self, q: &[f64]) -> Result<()> {
        let model = self.calibration.leader.model();
        if q.len() != model.nq() {
            return Err(Error::Leader(format!(
                "{} joint values; expected {} for {} ({})",
                q.len(),
                model.nq(),
                model.name(),
                model
                    .actuated_joints()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::Leader(format!(
                "joint {k} is {}: expected a finite value",
                q[k]
            )));
        }
        Ok(())
    }

    /// Sets the leader's joints (checked), or `None`: no valid leader (stale or bad input), the
    /// follower stops where it is and holds there until a valid leader returns.
    pub fn set_leader(&mut self, q: Option<&[f64]>) -> Result<()> {
        match q {
            Some(q) => {
                self.check_leader(q)?;
                let mut expert = std::mem::take(&mut self.ctx.expert);
                self.calibration.expert_poses(
                    q,
                    &mut self.leader_config,
                    &mut self.leader_fk,
                    &mut expert,
                );
                self.ctx.expert = expert;
                self.ctx.leader_valid = true;
            }
            None => {
                if self.ctx.leader_valid {
                    self.ctx.hold.clone_from(&self.q);
                }
                self.ctx.leader_valid = false;
            }
        }
        Ok(())
    }

    /// The resolved acceleration at the current state (every RMP, pushforward, pullback,
    /// resolve).
    pub fn acceleration(&mut self) -> DVector<f64> {
        let mut spheres = std::mem::take(&mut self.ctx.spheres);
        self.arm
            .spheres(&self.q, &self.qd, &self.spheres, &mut spheres);
        self.ctx.spheres = spheres;
        self.flow.acceleration(&self.ctx, &self.q, &self.qd)
    }

    /// One control cycle: resolve and integrate (semi-implicit Euler), clamping as a last guard.
    pub fn step(&mut self) -> CycleReport {
        let qdd = self.acceleration();
        let mut clamped = 0;
        for k in 0..self.q.len() {
            let (lo, hi, vmax) = self.limits[k];
            let mut v = self.qd[k] + qdd[k] * self.dt;
            if v.abs() > vmax {
                v = v.signum() * vmax;
                clamped += 1;
            }
            let mut q = self.q[k] + v * self.dt;
            if q < lo || q > hi {
                q = q.clamp(lo, hi);
                v = 0.0;
                clamped += 1;
            }
            self.q[k] = q;
            self.qd[k] = v;
        }
        CycleReport {
            d_c: self.d_c(),
            clamped,
        }
    }

    /// The damped-least-squares baseline on this follower's tool (the benchmark's anchor).
    pub fn ik_baseline(&self) -> DlsIk {
        let model = self.calibration.follower.model().clone();
        DlsIk::new(
            ArmKinematics::new(model, Isometry3::identity()),
            self.tool.1,
            0.05,
            0.3,
        )
    }

    /// One cycle of the IK baseline in place of the RMPs: a DLS step toward the leader's tool
    /// pose, speeds clamped to their limits and positions to theirs (each clamp counted); without
    /// a valid leader it holds still.
    pub fn step_ik(&mut self, ik: &mut DlsIk) -> CycleReport {
        let mut clamped = 0;
        if self.following() {
            let target = self.ctx.expert[self.tool.0];
            let dq = ik.step(&self.q, &target);
            for k in 0..self.q.len() {
                let (lo, hi, vmax) = self.limits[k];
                let v = dq[k] / self.dt;
                clamped += usize::from(v.abs() > vmax);
                let v = v.clamp(-vmax, vmax);
                let q = self.q[k] + v * self.dt;
                clamped += usize::from(q < lo || q > hi);
                self.qd[k] = v;
                self.q[k] = q.clamp(lo, hi);
            }
        } else {
            self.qd.iter_mut().for_each(|v| *v = 0.0);
        }
        CycleReport {
            d_c: self.d_c(),
            clamped,
        }
    }

    /// Whether the follower follows (false: holding, the leader stale or invalid).
    pub fn following(&self) -> bool {
        self.ctx.leader_valid
    }

    /// d_C between the leader (as last set) and the follower now, m.
    pub fn d_c(&mut self) -> f64 {
        let model = self.calibration.follower.model();
        self.follower_config.q.copy_from_slice(&self.q);
        self.follower_fk.update(model, &self.follower_config);
        self.calibration
            .follower
            .node_poses(&self.follower_fk, &mut self.follower_poses);
        self.calibration.correspondence().divergence(
            &self.metric,
            &self.ctx.expert,
            &self.follower_poses,
        )
    }

    /// The follower's link poses now (for drawing and measuring).
    pub fn link_poses(&mut self) -> &[Isometry3<f64>] {
        let model = self.calibration.follower.model();
        self.follower_config.q.copy_from_slice(&self.q);
        self.follower_fk.update(model, &self.follower_config);
        &self.follower_fk.link_poses
    }
}

/// Each joint's (lower, upper, velocity) limits, configuration order: the follower takes 1-DoF
/// joints with limits only.
fn joint_limits(model: &KinematicModel) -> Result<Vec<(f64, f64, f64)>> {
    let mut limits = Vec::with_capacity(model.nq());
    for j in model.actuated_joints() {
        if j.kind.dof() != 1 {
            return Err(Error::config(
                "follower",
                format!(
                    "joint {} has {} coordinates; the follower takes 1-DoF joints",
                    j.name,
                    j.kind.dof()
                ),
            ));
        }
        let l = j
            .limits
            .ok_or_else(|| Error::config("follower", format!("joint {} has no limits", j.name)))?;
        limits.push((l.lower, l.upper, l.velocity));
    }
    Ok(limits)
}

/// A barrier at each end of each joint's range and a velocity limit per joint.
fn add_limit_rmps(
    flow: &mut RmpFlow<Context>,
    model: &KinematicModel,
    limits: &[(f64, f64, f64)],
    jl: &crate::config::JointLimitConfig,
) {
    let joint_names: Vec<String> = model.actuated_joints().map(|j| j.name.clone()).collect();
    for (k, &(lo, hi, vmax)) in limits.iter().enumerate() {
        for (side, sign, offset) in [
            ("lower", 1.0, lo + jl.margin),
            ("upper", -1.0, hi - jl.margin),
        ] {
            flow.add(
                format!("joint_limit/{}/{side}", joint_names[k]),
                None,
                Box::new(Coordinate {
                    index: k,
                    sign,
                    offset,
                }),
                Some(Box::new(jl.barrier)),
            );
        }
        flow.add(
            format!("velocity_limit/{}", joint_names[k]),
            None,
            Box::new(Coordinate {
                index: k,
                sign: 1.0,
                offset: 0.0,
            }),
            Some(Box::new(VelocityLimit {
                limit: vmax,
                onset: jl.velocity_onset,
                gain: jl.velocity_gain,
                weight: jl.velocity_weight,
            })),
        );
    }
}

/// Each link sphere's distance to each obstacle, and the gaps between spheres of links more
/// than `skip_neighbours` moving joints apart, as barriers.
fn add_collision_rmps(
    flow: &mut RmpFlow<Context>,
    model: &KinematicModel,
    spheres: &[LinkSphere],
    cfg: &TeleopConfig,
) {
    let r = &cfg.rmp;
    let link_name = |l: usize| model.links()[l].name.clone();
    if !cfg.obstacle.is_empty() {
        for (k, s) in spheres.iter().enumerate() {
            let point = flow.add(
                format!("sphere/{}/{k}", link_name(s.link)),
                None,
                Box::new(LinkPoint { sphere: k }),
                None,
            );
            for (o, obstacle) in cfg.obstacle.iter().enumerate() {
                flow.add(
                    format!("obstacle/{o}/{}/{k}", link_name(s.link)),
                    Some(point),
                    Box::new(ObstacleDistance {
                        radius: s.radius,
                        obstacle: obstacle.clone(),
                    }),
                    Some(Box::new(r.obstacle)),
                );
            }
        }
    }
    let watched = if r.self_collision.enabled {
        spheres.len()
    } else {
        0
    };
    for a in 0..watched {
        for b in a + 1..watched {
            let (sa, sb) = (spheres[a], spheres[b]);
            if neighbours(model, sa.link, sb.link, r.self_collision.skip_neighbours) {
                continue;
            }
            flow.add(
                format!(
                    "self_collision/{}/{}",
                    link_name(sa.link),
                    link_name(sb.link)
                ),
                None,
                Box::new(SphereGap {
                    spheres: [a, b],
                    radii: [sa.radius, sb.radius],
                }),
                Some(Box::new(r.self_collision.barrier)),
            );
        }
    }
}
