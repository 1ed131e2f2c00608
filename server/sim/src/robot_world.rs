//! A URDF robot as a rapier3d multibody (reduced coordinates) on a ground plane, driven by PD
//! joints. One `RobotWorld` is one environment; batches hold many.

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::{Configuration, ForwardKinematics, KinematicModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use crate::build;
use crate::config::{PdModel, PhysicsConfig};
use crate::error::Result;

/// The angular X axis in rapier's spatial layout (3 linear, then 3 angular): the axis every
/// revolute joint here turns about.
const ANG_X: usize = 3;
/// rapier's own damping of a free angular degree of freedom (`default_damping`), kept.
const DEFAULT_DAMPING: f32 = 0.1;

/// One motor-driven joint.
#[derive(Clone, Debug)]
pub(crate) struct Actuator {
    pub(crate) handle: MultibodyJointHandle,
    pub(crate) q_offset: usize,
    pub(crate) kp: f32,
    pub(crate) kd: f32,
    /// The joint damping that goes with the spring PD: kd, or with `spring_damping_correction`
    /// max(kd - kp h, 0), since backward Euler on the spring already damps by kp h per solver
    /// substep h.
    pub(crate) spring_kd: f32,
    pub(crate) effort: f32,
    pub(crate) lower: f64,
    pub(crate) upper: f64,
}

/// Robot state read back from the simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotState {
    /// Base pose and joint positions.
    pub config: Configuration,
    /// Base linear velocity, world frame (m/s).
    pub base_linear_velocity: Vector3<f64>,
    /// Base angular velocity, world frame (rad/s).
    pub base_angular_velocity: Vector3<f64>,
    /// Joint velocities (rad/s), in configuration order.
    pub joint_velocities: Vec<f64>,
}

/// A robot in its own physics world.
pub struct RobotWorld {
    world: PhysicsWorld,
    model: KinematicModel,
    root: RigidBodyHandle,
    actuators: Vec<Actuator>,
    config: PhysicsConfig,
}

pub(crate) fn v3(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

pub(crate) fn pose(p: &Isometry3<f64>) -> Pose {
    let q = p.rotation.quaternion();
    Pose::from_parts(
        v3(&p.translation.vector),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

fn isometry(p: &Pose) -> Isometry3<f64> {
    let (t, r) = (p.translation, p.rotation);
    Isometry3::from_parts(
        Translation3::new(t.x as f64, t.y as f64, t.z as f64),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            r.w as f64, r.x as f64, r.y as f64, r.z as f64,
        )),
    )
}

impl RobotWorld {
    /// Builds the world: the robot from `model` (tree, joints, limits) and `robot` (the same URDF's
    /// inertials and collision shapes) at configuration `init`, and a ground plane at z = 0. The
    /// stages are rapier's (`build.rs`): the world, the ground, a body and its colliders per
    /// simulated link, then a multibody joint per URDF joint.
    pub fn new(
        model: &KinematicModel,
        robot: &urdf_rs::Robot,
        config: &PhysicsConfig,
        init: &Configuration,
    ) -> Result<Self> {
        config.validate()?;
        model.check_configuration(init)?;
        build::check_ground_contact(model, config)?;
        let mut world = build::world(config);
        build::ground(&mut world, config);
        let mut fk = ForwardKinematics::new(model);
        fk.update(model, init);
        let mut bodies: Vec<Option<RigidBodyHandle>> = vec![None; model.links().len()];
        for (l, link) in model.links().iter().enumerate() {
            let urdf = robot
                .links
                .iter()
                .find(|u| u.name == link.name)
                .ok_or_else(|| {
                    build::unsupported(
                        model,
                        format!("link {:?} is not in the URDF given", link.name),
                    )
                })?;
            let Some(handle) = build::body(&mut world, model, l, urdf, &fk.link_poses[l], config)
            else {
                continue; // a massless frame (sensor, helper): nothing to simulate
            };
            build::colliders(&mut world, model, handle, &link.name, urdf, config)?;
            bodies[l] = Some(handle);
        }
        build::check_ground_shapes(&world, model, config)?;
        let root = bodies[model.root()].ok_or_else(|| {
            build::unsupported(
                model,
                format!(
                    "the root link {:?} has no mass and no shape and a moving joint below it: the floating base is the root link, so it must be the robot's body or a frame fixed to it (remove that link and its joint)",
                    model.links()[model.root()].name
                ),
            )
        })?;
        let mut actuators = Vec::new();
        for joint in model.joints() {
            if let Some(a) = build::joint(&mut world, model, joint, &bodies, config)? {
                actuators.push(a);
            }
        }
        let mut me = Self {
            world,
            model: model.clone(),
            root,
            actuators,
            config: config.clone(),
        };
        // Joints start at zero in rapier: move them to the initial configuration.
        for a in &me.actuators {
            if let Some((mb, link)) = me.world.multibody_joints.get_mut(a.handle) {
                mb.link_mut(link)
                    .expect("link of its own joint")
                    .joint
                    .apply_displacement(&[init.q[a.q_offset] as f32]);
            }
        }
        me.refresh_kinematics();
        let targets: Vec<f64> = init.q.clone();
        me.set_targets(&targets);
        Ok(me)
    }

    /// Sets the base's linear and angular velocity (world frame, m/s and rad/s) and the joint
    /// velocities (configuration order), e.g. to start from a moving reference state.
    pub fn set_velocities(
        &mut self,
        base_linear: &Vector3<f64>,
        base_angular: &Vector3<f64>,
        joint_velocities: &[f64],
    ) {
        let multibody = self.root_multibody();
        let w = &mut self.world;
        let offsets: Vec<(usize, usize)> = self
            .actuators
            .iter()
            .filter_map(|a| {
                w.multibody_joints.get(a.handle).map(|(mb, l)| {
                    (
                        a.q_offset,
                        mb.link(l).expect("link of its own joint").assembly_id(),
                    )
                })
            })
            .collect();
        let Some(mb) = w.multibody_joints.get_multibody_mut(multibody) else {
            return;
        };
        let mut v = mb.generalized_velocity_mut();
        // A free root's generalized velocity is its body's world velocity: linear, then angular.
        for k in 0..3 {
            v[k] = base_linear[k] as f32;
            v[3 + k] = base_angular[k] as f32;
        }
        for (q, at) in offsets {
            v[at] = joint_velocities[q] as f32;
        }
        let root = &mut w.bodies[self.root];
        root.set_linvel(
            rapier3d::math::Vector::new(
                base_linear.x as f32,
                base_linear.y as f32,
                base_linear.z as f32,
            ),
            false,
        );
        root.set_angvel(
            rapier3d::math::Vector::new(
                base_angular.x as f32,
                base_angular.y as f32,
                base_angular.z as f32,
            ),
            false,
        );
    }

    /// An external shove: adds `dv` (m/s, world frame) to the base's linear velocity.
    pub fn push(&mut self, dv: &Vector3<f64>) {
        let multibody = self.root_multibody();
        let w = &mut self.world;
        if let Some(mb) = w.multibody_joints.get_multibody_mut(multibody) {
            let mut v = mb.generalized_velocity_mut();
            for k in 0..3 {
                v[k] += dv[k] as f32;
            }
        }
        let root = &mut w.bodies[self.root];
        let lin =
            root.linvel() + rapier3d::math::Vector::new(dv.x as f32, dv.y as f32, dv.z as f32);
        root.set_linvel(lin, false);
    }

    /// Recomputes every body pose from the root pose and joint coordinates.
    fn refresh_kinematics(&mut self) {
        let multibody = self.root_multibody();
        let w = &mut self.world;
        if let Some(mb) = w.multibody_joints.get_multibody_mut(multibody) {
            mb.forward_kinematics(&w.bodies, true);
            mb.update_rigid_bodies(&mut w.bodies, false);
        }
    }

    /// The multibody the root body (and so every joint) belongs to.
    fn root_multibody(&self) -> MultibodyIndex {
        self.world
            .multibody_joints
            .rigid_body_link(self.root)
            .expect("the root is in the multibody")
            .multibody
    }

    /// The settings in use.
    pub fn config(&self) -> &PhysicsConfig {
        &self.config
    }
    /// The kinematic model.
    pub fn model(&self) -> &KinematicModel {
        &self.model
    }

    /// Sets PD position targets (radians, configuration order), clipped to the joint limits.
    pub fn set_targets(&mut self, targets: &[f64]) {
        let spring = self.config.pd == PdModel::Spring;
        for a in &self.actuators {
            let t = targets[a.q_offset].clamp(a.lower, a.upper) as f32;
            let Some((mb, link)) = self.world.multibody_joints.get_mut(a.handle) else {
                continue;
            };
            let at = mb.link(link).expect("link of its own joint").assembly_id();
            // The spring cannot clamp its torque: a joint that would saturate now takes the motor.
            let fits = spring && {
                let l = mb.link(link).expect("link of its own joint");
                let (q, qd) = (l.joint().coords()[ANG_X], mb.generalized_velocity()[at]);
                (a.kp * (t - q) - a.kd * qd).abs() <= a.effort
            };
            mb.damping_mut()[at] = DEFAULT_DAMPING + if fits { a.spring_kd } else { 0.0 };
            let joint = &mut mb.link_mut(link).expect("link of its own joint").joint;
            if fits {
                joint.set_spring(ANG_X, a.kp, t);
                joint.data.motor_axes.remove(JointAxesMask::ANG_X);
            } else {
                joint.set_spring(ANG_X, 0.0, 0.0);
                joint
                    .data
                    .set_motor_position(JointAxis::AngX, t, a.kp, a.kd);
                joint.data.set_motor_max_force(JointAxis::AngX, a.effort);
            }
        }
    }

    /// Advances one control step (`decimation` physics steps). Returns false, having stopped,
    /// when the state went non-finite or rapier failed on it (it panics on infinite states):
    /// such a world is broken and must be rebuilt.
    pub fn step(&mut self) -> bool {
        if !self.is_finite() {
            return false;
        }
        for _ in 0..self.config.decimation {
            let world = &mut self.world;
            if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| world.step())).is_err()
                || !self.is_finite()
            {
                return false;
            }
        }
        true
    }

    /// Whether the base pose and every generalized velocity are finite.
    fn is_finite(&self) -> bool {
        let w = &self.world;
        let body = &w.bodies[self.root];
        let p = body.position();
        let pose_ok = p.translation.is_finite() && p.rotation.is_finite();
        let link = w.multibody_joints.rigid_body_link(self.root);
        let vel_ok = link
            .and_then(|l| w.multibody_joints.get_multibody(l.multibody))
            .is_none_or(|mb| mb.generalized_velocity().iter().all(|v| v.is_finite()));
        pose_ok && vel_ok
    }

    /// Total simulated mass, kg.
    pub fn mass(&self) -> f64 {
        self.world
            .bodies
            .iter()
            .filter(|(_, b)| b.is_dynamic())
            .map(|(_, b)| b.mass() as f64)
            .sum()
    }

    /// Whole-body centre of mass, world frame.
    pub fn center_of_mass(&self) -> Vector3<f64> {
        let (mut m, mut c) = (0.0f64, Vector3::zeros());
        for (_, b) in self.world.bodies.iter() {
            if b.is_dynamic() {
                let p = b.center_of_mass();
                c += Vector3::new(p.x as f64, p.y as f64, p.z as f64) * b.mass() as f64;
                m += b.mass() as f64;
            }
        }
        c / m
    }

    /// Joint torques the PD motors command for the current targets and state (clipped to the
    /// effort limits), configuration order. Used for torque penalties.
    pub fn pd_torques(&self, targets: &[f64], state: &RobotState, out: &mut [f64]) {
        for a in &self.actuators {
            let k = a.q_offset;
            let t = targets[k].clamp(a.lower, a.upper);
            let tau =
                a.kp as f64 * (t - state.config.q[k]) - a.kd as f64 * state.joint_velocities[k];
            out[k] = tau.clamp(-(a.effort as f64), a.effort as f64);
        }
    }

    /// Joint limits (lower, upper) in configuration order.
    pub fn joint_limits(&self) -> Vec<(f64, f64)> {
        let mut out = vec![(f64::NEG_INFINITY, f64::INFINITY); self.model.nq()];
        for a in &self.actuators {
            out[a.q_offset] = (a.lower, a.upper);
        }
        out
    }

    /// Reads the robot's state.
    pub fn state(&self) -> RobotState {
        let body = &self.world.bodies[self.root];
        let (lv, av) = (body.linvel(), body.angvel());
        let mut q = vec![0.0; self.model.nq()];
        let mut qd = vec![0.0; self.model.nq()];
        for a in &self.actuators {
            if let Some((mb, link)) = self.world.multibody_joints.get(a.handle) {
                let l = mb.link(link).expect("link of its own joint");
                q[a.q_offset] = l.joint().coords()[3] as f64;
                qd[a.q_offset] = mb.joint_velocity(l)[0] as f64;
            }
        }
        RobotState {
            config: Configuration {
                base: isometry(body.position()),
                q,
            },
            base_linear_velocity: Vector3::new(lv.x as f64, lv.y as f64, lv.z as f64),
            base_angular_velocity: Vector3::new(av.x as f64, av.y as f64, av.z as f64),
            joint_velocities: qd,
        }
    }
}
