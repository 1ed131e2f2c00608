//! The stages of building a [`RobotWorld`](crate::RobotWorld), in rapier's order: the physics
//! world, the ground, one rigid body per simulated link (mass properties from the URDF's
//! inertial), its colliders (the URDF's primitive collision shapes, or where a link has none its
//! collision meshes' convex hulls: `meshes.rs`), then one multibody joint per URDF joint with
//! its PD actuator.

use kinecorr_config::ConfigError;
use kinecorr_correspondence::KinematicModel;
use kinecorr_correspondence::kinematics::{Joint, JointKind, JointLimits, urdf_pose};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use crate::config::PhysicsConfig;
use crate::error::{Error, Result};
use crate::robot_world::{Actuator, pose, v3};

const ROBOT: Group = Group::GROUP_1;
const GROUND: Group = Group::GROUP_2;

/// The description cannot be simulated as given.
pub(crate) fn unsupported(model: &KinematicModel, message: String) -> Error {
    Error::Unsupported {
        model: model.name().to_owned(),
        message,
    }
}

/// Every `ground_contact` pattern names a link of `model`.
pub(crate) fn check_ground_contact(model: &KinematicModel, config: &PhysicsConfig) -> Result<()> {
    match config
        .ground_contact
        .iter()
        .find(|p| !model.links().iter().any(|l| l.name.contains(p.as_str())))
    {
        Some(p) => Err(ConfigError::key(
            "ground_contact",
            format!("{p:?} matches no link of {}", model.name()),
        )
        .into()),
        None => Ok(()),
    }
}

/// Something touches the ground: a robot whose ground-contact links have no collision shape
/// would fall through it without a word.
pub(crate) fn check_ground_shapes(
    world: &PhysicsWorld,
    model: &KinematicModel,
    config: &PhysicsConfig,
) -> Result<()> {
    // The ground's half-space is one collider; the robot's are the rest.
    if world.colliders.len() > 1 {
        return Ok(());
    }
    let which = if config.ground_contact.is_empty() {
        "no link".to_string()
    } else {
        format!(
            "no link matching ground_contact {:?}",
            config.ground_contact
        )
    };
    Err(unsupported(
        model,
        format!(
            "{which} has a collision shape (a primitive, or a mesh on a link without primitives), so nothing would touch the ground: add <collision> shapes for the feet"
        ),
    ))
}

/// An empty world with gravity and the configured step and solver passes.
pub(crate) fn world(config: &PhysicsConfig) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    let ip = &mut world.integration_parameters;
    ip.dt = config.dt as f32;
    ip.num_solver_iterations = config.substeps;
    ip.num_internal_pgs_iterations = config.pgs_iterations;
    world
}

/// A fixed half-space at z = 0 that touches the robot's ground-contact shapes only.
pub(crate) fn ground(world: &mut PhysicsWorld, config: &PhysicsConfig) {
    let ground = world.bodies.insert(RigidBodyBuilder::fixed());
    let collider = ColliderBuilder::halfspace(rapier3d::na::Unit::new_unchecked(Vector::Z))
        .friction(config.friction as f32)
        .collision_groups(InteractionGroups::new(
            GROUND,
            ROBOT,
            InteractionTestMode::And,
        ))
        .build();
    world
        .colliders
        .insert_with_parent(collider, ground, &mut world.bodies);
}

/// The body of link `l` at `at`, with the URDF's mass, centre of mass and inertia tensor; None for
/// a massless frame without shapes (a sensor or helper frame: nothing to simulate).
pub(crate) fn body(
    world: &mut PhysicsWorld,
    model: &KinematicModel,
    l: usize,
    urdf: &urdf_rs::Link,
    at: &Isometry3<f64>,
    config: &PhysicsConfig,
) -> Option<RigidBodyHandle> {
    let link = &model.links()[l];
    let fixed_root = config.fixed_base && l == model.root();
    let massless = link.mass <= 0.0 && urdf.collision.is_empty();
    if massless && !fixed_root && !carried_root(model, l) {
        return None;
    }
    let inertial = &urdf.inertial;
    let frame = urdf_pose(&inertial.origin);
    let i = &inertial.inertia;
    let tensor = if massless {
        // A frame carried by the body: a gram with a tiny inertia keeps the mass matrix regular.
        Matrix3::identity() * 1e-7
    } else {
        Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        )
    };
    let r = frame.rotation.to_rotation_matrix();
    let inertia = r.matrix() * tensor * r.matrix().transpose() * config.mass_scale;
    let inertia = Matrix::from_cols_array(&std::array::from_fn::<f32, 9, _>(|k| {
        inertia[(k % 3, k / 3)] as f32
    }));
    let mass = MassProperties::with_inertia_matrix(
        v3(&frame.translation.vector),
        (link.mass.max(1e-3) * config.mass_scale) as f32,
        inertia,
    );
    let builder = if fixed_root {
        RigidBodyBuilder::fixed()
    } else {
        RigidBodyBuilder::dynamic()
    };
    let body = builder
        .pose(pose(at))
        .additional_mass_properties(mass)
        .can_sleep(false)
        .build();
    Some(world.bodies.insert(body))
}

/// The link's collision shapes (primitives, or its meshes' convex hulls where it has none), in
/// the groups its contacts need: the ground if `ground_contact` names it, the other links with
/// `self_collision`.
pub(crate) fn colliders(
    world: &mut PhysicsWorld,
    model: &KinematicModel,
    body: RigidBodyHandle,
    link_name: &str,
    urdf: &urdf_rs::Link,
    config: &PhysicsConfig,
) -> Result<()> {
    let touches_ground = config.ground_contact.is_empty()
        || config
            .ground_contact
            .iter()
            .any(|p| link_name.contains(p.as_str()));
    let filter = match (touches_ground, config.self_collision) {
        (true, true) => ROBOT | GROUND,
        (true, false) => GROUND,
        (false, true) => ROBOT,
        (false, false) => Group::NONE,
    };
    let shapes = if filter == Group::NONE {
        Vec::new()
    } else {
        crate::clearance::link_shapes(urdf).map_err(|m| unsupported(model, m))?
    };
    for (shape, local) in shapes {
        let collider = ColliderBuilder::new(shape)
            .position(pose(&local))
            .density(0.0)
            .friction(config.friction as f32)
            .collision_groups(InteractionGroups::new(
                ROBOT,
                filter,
                InteractionTestMode::And,
            ))
            .build();
        world
            .colliders
            .insert_with_parent(collider, body, &mut world.bodies);
    }
    // Mass properties are otherwise only computed at the first step.
    world.bodies[body].recompute_mass_properties_from_colliders(&world.colliders);
    Ok(())
}

/// A massless root frame fixed to the body below it (ROS's `base_link` convention, or a `world`
/// link): it floats with that body as a gram-heavy frame, so the floating base stays the root
/// link the model's base pose names.
fn carried_root(model: &KinematicModel, l: usize) -> bool {
    l == model.root() && {
        let below: Vec<_> = model.joints().iter().filter(|j| j.parent == l).collect();
        !below.is_empty() && below.iter().all(|j| j.kind.dof() == 0)
    }
}

/// The rotation taking +X to `axis` (rapier's revolute joints turn about their frames' X).
fn x_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

/// The multibody joint of `joint` between its child's body and the nearest simulated ancestor,
/// and the PD actuator of a one-degree-of-freedom joint. None for a fixed joint to a frame that
/// is not simulated.
pub(crate) fn joint(
    world: &mut PhysicsWorld,
    model: &KinematicModel,
    joint: &Joint,
    bodies: &[Option<RigidBodyHandle>],
    config: &PhysicsConfig,
) -> Result<Option<Actuator>> {
    let Some(child) = bodies[joint.child] else {
        if joint.kind.dof() > 0 {
            return Err(unsupported(
                model,
                format!(
                    "joint {:?} moves link {:?}, which has no mass and no shape",
                    joint.name,
                    model.links()[joint.child].name
                ),
            ));
        }
        return Ok(None);
    };
    // Walk up past skipped (massless) links to the nearest simulated ancestor.
    let mut parent_link = joint.parent;
    let mut offset = joint.origin;
    while bodies[parent_link].is_none() {
        let j = model.links()[parent_link]
            .parent_joint
            .expect("the root is simulated");
        offset = model.joints()[j].origin * offset;
        parent_link = model.joints()[j].parent;
    }
    let parent = bodies[parent_link].expect("found above");
    let data = match &joint.kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
            let turn = x_to(&axis.into_inner());
            let mut b = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(pose(&(offset * turn)))
                .local_frame2(pose(&Isometry3::from_parts(Translation3::identity(), turn)))
                .motor_model(JointAxis::AngX, MotorModel::ForceBased);
            if let (JointKind::Revolute { .. }, Some(l)) = (&joint.kind, joint.limits) {
                b = b.limits(JointAxis::AngX, [l.lower as f32, l.upper as f32]);
            }
            b.build()
        }
        JointKind::Fixed => GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_frame1(pose(&offset))
            .build(),
        other => {
            return Err(unsupported(
                model,
                format!(
                    "joint {:?} is {other:?}; the simulation drives revolute, continuous and fixed joints",
                    joint.name
                ),
            ));
        }
    };
    let handle = world
        .multibody_joints
        .insert(parent, child, data, true)
        .ok_or_else(|| unsupported(model, format!("joint {:?} closes a loop", joint.name)))?;
    if joint.kind.dof() != 1 {
        return Ok(None);
    }
    let gains = config.gains_for(&joint.name).ok_or_else(|| {
        ConfigError::key("gains", format!("no entry matches joint {:?}", joint.name))
    })?;
    if let Some(l) = &joint.limits {
        // urdf-rs reads a missing <limit> as zeros: a joint that could neither move nor push.
        if !(l.effort.is_finite() && l.effort > 0.0) {
            return Err(unsupported(
                model,
                format!(
                    "joint {:?} has effort {} in its <limit> (a missing <limit> reads as 0): expected its torque or force limit, > 0",
                    joint.name, l.effort
                ),
            ));
        }
        if l.lower.partial_cmp(&l.upper) != Some(std::cmp::Ordering::Less) {
            return Err(unsupported(
                model,
                format!(
                    "joint {:?} has the range [{}, {}] in its <limit>: expected lower < upper (a missing <limit> reads as [0, 0])",
                    joint.name, l.lower, l.upper
                ),
            ));
        }
    }
    let limits = joint.limits.unwrap_or(JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        effort: f64::INFINITY,
        velocity: f64::INFINITY,
    });
    let spring_kd = if config.spring_damping_correction {
        let h = config.dt / config.substeps as f64;
        (gains.kd - gains.kp * h).max(0.0)
    } else {
        gains.kd
    };
    Ok(Some(Actuator {
        handle,
        q_offset: joint.q_offset,
        kp: gains.kp as f32,
        kd: gains.kd as f32,
        spring_kd: spring_kd as f32,
        effort: (limits.effort * config.torque_limit_scale) as f32,
        lower: limits.lower,
        upper: limits.upper,
    }))
}
