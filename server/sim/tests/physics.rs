//! The H1 in rapier: model facts, standing with the stiff set, falling with the real gains,
//! determinism and configuration errors.

use kinecorr_correspondence::{Configuration, KinematicModel};
use kinecorr_sim::{PhysicsConfig, RobotWorld};
use nalgebra::Isometry3;

fn h1() -> (KinematicModel, urdf_rs::Robot) {
    let path =
        std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
            .join("../../configs/robots/h1.urdf");
    (
        KinematicModel::from_urdf_file(&path).unwrap(),
        urdf_rs::read_file(&path).unwrap(),
    )
}

/// H1 standing (hip pitch -0.4, knee 0.8, ankle -0.4) with its soles 2 mm above the ground.
fn standing(model: &KinematicModel) -> Configuration {
    let mut c = model.zero_configuration();
    for side in ["left", "right"] {
        model
            .set_joint(&mut c, &format!("{side}_hip_pitch_joint"), &[-0.4])
            .unwrap();
        model
            .set_joint(&mut c, &format!("{side}_knee_joint"), &[0.8])
            .unwrap();
        model
            .set_joint(&mut c, &format!("{side}_ankle_joint"), &[-0.4])
            .unwrap();
    }
    c.base = Isometry3::translation(0.0, 0.0, 0.975);
    c
}

#[test]
fn the_simulated_h1_has_19_motors_and_its_mass() {
    let (model, urdf) = h1();
    let init = standing(&model);
    let w = RobotWorld::new(&model, &urdf, &PhysicsConfig::motor(), &init).unwrap();
    assert!((w.mass() - 59.338).abs() < 0.01, "mass {}", w.mass());
    let s = w.state();
    assert_eq!(s.config.q.len(), 19);
    let err = s
        .config
        .q
        .iter()
        .zip(&init.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-6, "joints start where asked: {err}");
    assert!((s.config.base.translation.vector - init.base.translation.vector).norm() < 1e-6);
}

#[test]
fn with_the_stand_gains_h1_stands_still_for_20_seconds() {
    let (model, urdf) = h1();
    let init = standing(&model);
    let mut w = RobotWorld::new(&model, &urdf, &PhysicsConfig::stand(), &init).unwrap();
    w.step();
    let start = w.state().config.base.translation.vector;
    for _ in 0..1000 {
        w.step(); // 50 Hz: 20 s
    }
    let s = w.state();
    let end = s.config.base.translation.vector;
    assert!(
        (end - start).xy().norm() < 0.03,
        "drifted {:.3} m",
        (end - start).xy().norm()
    );
    assert!(
        (end.z - start.z).abs() < 0.02,
        "pelvis moved {:.3} m vertically",
        end.z - start.z
    );
    assert!(
        s.base_linear_velocity.norm() < 0.05,
        "still moving at {:.3} m/s",
        s.base_linear_velocity.norm()
    );
}

#[test]
fn with_the_real_gains_and_torque_limits_passive_pd_falls() {
    // An inverted pendulum this tall needs active balance (MuJoCo's H1 tips over too).
    let (model, urdf) = h1();
    let init = standing(&model);
    let mut w = RobotWorld::new(&model, &urdf, &PhysicsConfig::motor(), &init).unwrap();
    for _ in 0..150 {
        w.step(); // 3 s
    }
    assert!(
        w.state().config.base.translation.vector.z < 0.5,
        "pelvis at {}",
        w.state().config.base.translation.vector.z
    );
}

#[test]
fn the_same_start_gives_the_same_trajectory_bit_for_bit() {
    let (model, urdf) = h1();
    let init = standing(&model);
    let run = || {
        let mut w = RobotWorld::new(&model, &urdf, &PhysicsConfig::motor(), &init).unwrap();
        let mut targets = init.q.clone();
        let mut out = Vec::new();
        for k in 0..100 {
            targets[3] = 0.8 + 0.2 * (k as f64 * 0.1).sin();
            w.set_targets(&targets);
            w.step();
            out.push(w.state());
        }
        out
    };
    assert_eq!(run(), run());
}

#[test]
fn bad_physics_settings_are_rejected_by_key() {
    let (model, urdf) = h1();
    let init = standing(&model);
    let err = |c: PhysicsConfig| {
        RobotWorld::new(&model, &urdf, &c, &init)
            .err()
            .expect("rejected")
            .to_string()
    };
    assert!(
        err(PhysicsConfig {
            dt: 0.0,
            ..Default::default()
        })
        .contains("dt")
    );
    assert!(
        err(PhysicsConfig {
            friction: -1.0,
            ..Default::default()
        })
        .contains("friction")
    );
    let mut no_gains = PhysicsConfig::motor();
    no_gains.gains.remove("elbow");
    assert!(err(no_gains).contains("no entry matches joint \"left_elbow_joint\""));
    let mut wrong = init.clone();
    wrong.q.pop();
    assert!(
        RobotWorld::new(&model, &urdf, &PhysicsConfig::motor(), &wrong)
            .err()
            .unwrap()
            .to_string()
            .contains("expected 19")
    );
}

#[test]
fn only_the_links_named_in_ground_contact_touch_the_ground() {
    let (model, urdf) = h1();
    let init = standing(&model);
    // The real gains cannot hold H1 up: after 4 s it lies on the ground, resting on its links,
    // unless only the feet have shapes, when the body sinks through the ground about the feet.
    let pelvis_after_fall = |config: PhysicsConfig| {
        let mut w = RobotWorld::new(&model, &urdf, &config, &init).unwrap();
        for _ in 0..200 {
            w.step();
        }
        w.state().config.base.translation.vector.z
    };
    let all = pelvis_after_fall(PhysicsConfig::motor());
    let feet = pelvis_after_fall(PhysicsConfig {
        ground_contact: vec!["ankle".into()],
        ..PhysicsConfig::motor()
    });
    println!("pelvis after the fall: every link {all:.3} m, feet only {feet:.3} m");
    assert!(all > 0.03 && all < 0.6, "fallen onto its links: {all}");
    assert!(
        feet < 0.0,
        "through the ground with feet-only contact: {feet}"
    );
    let typo = PhysicsConfig {
        ground_contact: vec!["ankel".into()],
        ..PhysicsConfig::motor()
    };
    let err = RobotWorld::new(&model, &urdf, &typo, &init)
        .err()
        .expect("a pattern that matches nothing")
        .to_string();
    assert!(
        err.contains("ground_contact") && err.contains("\"ankel\" matches no link"),
        "{err}"
    );
}

/// The spring PD cannot clamp its torque, so a joint whose PD torque would pass its effort limit
/// takes the clamped motor for that step: the first step of a saturating target moves the knee
/// like the motor does, not like an unclamped spring (kp 200 x 1.5 rad = 300 N m against 10).
#[test]
fn a_saturating_spring_target_is_clamped_like_the_motor() {
    let (model, urdf) = h1();
    let init = standing(&model);
    let knee = model.joint_index("left_knee_joint").unwrap();
    let k = model.joints()[knee].q_offset;
    let velocity = |pd: kinecorr_sim::PdModel, scale: f64| {
        let cfg = PhysicsConfig {
            dt: 0.02,
            decimation: 1,
            substeps: 2,
            pd,
            torque_limit_scale: scale,
            ..PhysicsConfig::motor()
        };
        let mut w = RobotWorld::new(&model, &urdf, &cfg, &init).unwrap();
        let mut target = init.q.clone();
        target[k] += 1.5;
        w.set_targets(&target);
        assert!(w.step());
        w.state().joint_velocities[k]
    };
    use kinecorr_sim::PdModel::{Motor, Spring};
    // Knee effort 300 N m: scaled to 10 N m the PD torque (300 N m) saturates.
    let (motor, spring) = (
        velocity(Motor, 10.0 / 300.0),
        velocity(Spring, 10.0 / 300.0),
    );
    assert!(
        (spring - motor).abs() <= 0.2 * motor.abs().max(0.05),
        "spring {spring} vs motor {motor}"
    );
    let free = velocity(Spring, 1.0);
    assert!(
        free > 3.0 * spring.abs(),
        "unsaturated, the spring drives the knee much faster: {free} vs {spring}"
    );
}

#[test]
fn a_fixed_base_stays_where_it_was_put_and_a_free_one_falls() {
    let (model, urdf) = h1();
    let mut init = standing(&model);
    init.base = Isometry3::translation(0.0, 0.0, 2.0);
    let height = |fixed: bool| {
        let cfg = PhysicsConfig {
            fixed_base: fixed,
            ..PhysicsConfig::motor()
        };
        let mut w = RobotWorld::new(&model, &urdf, &cfg, &init).unwrap();
        for _ in 0..25 {
            w.set_targets(&init.q);
            assert!(w.step());
        }
        w.state().config.base.translation.vector.z
    };
    assert!((height(true) - 2.0).abs() < 1e-4);
    assert!(height(false) < 1.0, "half a second of free fall from 2 m");
}

/// A URDF whose feet have no collision shape cannot stand on the ground: the error says so and
/// what to add, instead of a robot falling through the floor (meshes: `tests/meshes.rs`).
#[test]
fn a_robot_with_no_foot_shapes_is_refused_naming_the_fix() {
    let (model, mut urdf) = h1();
    for link in &mut urdf.links {
        link.collision.clear();
    }
    let init = standing(&model);
    let err = RobotWorld::new(&model, &urdf, &PhysicsConfig::default(), &init)
        .err()
        .expect("meshes only")
        .to_string();
    assert!(
        err.contains("no link matching ground_contact [\"ankle\"] has a collision shape")
            && err.contains("add <collision> shapes for the feet"),
        "{err}"
    );
    let every = PhysicsConfig {
        ground_contact: vec![],
        ..PhysicsConfig::default()
    };
    let err = RobotWorld::new(&model, &urdf, &every, &init)
        .err()
        .expect("meshes only")
        .to_string();
    assert!(err.contains("no link has a collision shape"), "{err}");
}

/// What a user's description needs and the errors it gets otherwise: a joint whose <limit> is
/// missing (read as zeros) or has no effort, and a massless root joined to the body by a moving
/// joint (the floating base must be the body or a frame fixed to it, which is simulated).
#[test]
fn joints_without_effort_or_range_and_a_moving_world_root_are_refused_by_name() {
    let path =
        std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
            .join("../../configs/robots/h1.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let build = |text: &str| {
        let urdf = urdf_rs::read_from_string(text).unwrap();
        let model = KinematicModel::from_urdf(&urdf, "edited.urdf").unwrap();
        let init = if model.joint_index("left_knee_joint").is_ok() {
            standing(&model)
        } else {
            model.zero_configuration()
        };
        RobotWorld::new(&model, &urdf, &PhysicsConfig::default(), &init)
            .err()
            .expect("refused")
            .to_string()
    };
    // The knee's <limit> with effort 0.
    let knee = text.find("<joint name=\"left_knee_joint\"").unwrap();
    let limit = knee + text[knee..].find("effort=\"").unwrap();
    let end = limit + text[limit + 8..].find('"').unwrap() + 8;
    let mut no_effort = text.clone();
    no_effort.replace_range(limit..=end, "effort=\"0\"");
    let e = build(&no_effort);
    assert!(
        e.contains("joint \"left_knee_joint\" has effort 0") && e.contains("expected its torque"),
        "{e}"
    );
    // The knee without any <limit>.
    let start = knee + text[knee..].find("<limit").unwrap();
    let stop = start + text[start..].find("/>").unwrap() + 2;
    let mut no_limit = text.clone();
    no_limit.replace_range(start..stop, "");
    let e = build(&no_limit);
    assert!(
        e.contains("left_knee_joint") && e.contains("missing <limit>"),
        "{e}"
    );
    // Fixed to a massless world link.
    let world = text.replacen(
        "<link name=\"pelvis\">",
        "<link name=\"world\"/>\n  <joint name=\"world_fixed\" type=\"fixed\"><parent link=\"world\"/><child link=\"pelvis\"/></joint>\n  <link name=\"pelvis\">",
        1,
    );
    // A massless root fixed to the body (ROS's base_link, or a world link) floats with it: the
    // robot stands as without it.
    let stand = |text: &str| {
        let urdf = urdf_rs::read_from_string(text).unwrap();
        let model = KinematicModel::from_urdf(&urdf, "edited.urdf").unwrap();
        let mut w = RobotWorld::new(&model, &urdf, &PhysicsConfig::stand(), &standing(&model))
            .expect("a carried root frame is simulated");
        for _ in 0..100 {
            w.step();
        }
        w.state().config.base.translation.vector.z
    };
    let (z_world, z_plain) = (stand(&world), stand(&text));
    assert!(
        z_plain > 0.9 && (z_world - z_plain).abs() < 0.005,
        "with a world root {z_world}, without {z_plain}"
    );
    // A massless root whose joints below move is still no body to float.
    let hinge = text.replacen(
        "<link name=\"pelvis\">",
        "<link name=\"world\"/>\n  <joint name=\"world_hinge\" type=\"revolute\"><parent link=\"world\"/><child link=\"pelvis\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>\n  <link name=\"pelvis\">",
        1,
    );
    let e = build(&hinge);
    assert!(
        e.contains("root link \"world\" has no mass") && e.contains("remove that link"),
        "{e}"
    );
}
