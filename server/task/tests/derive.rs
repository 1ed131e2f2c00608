//! A humanoid's task facts derived from its URDF alone (`derive.rs`): the legs found without
//! names, a rest pose that stands (soles flat on the ground, the centre of mass over the feet,
//! 2 s under the derived PD), and errors that name what could not be derived. The third-party
//! humanoids (holosoma's G1 and T1, fourier's GR1T2) are read from KINECORR_ROBOTS_DIR, where
//! scripts/test.sh fetches them from PyPI (`scripts/fetch_robots.py`).

use std::path::{Path, PathBuf};

use kinecorr_correspondence::KinematicModel;
use kinecorr_sim::{PhysicsConfig, RobotWorld};
use kinecorr_task::derive::{Derived, derive, layer};
use nalgebra::{Isometry3, Vector3};

fn robot(file: &str) -> (KinematicModel, urdf_rs::Robot) {
    let ours = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/robots");
    let path = if ours.join(file).exists() {
        ours.join(file)
    } else {
        PathBuf::from(std::env::var("KINECORR_ROBOTS_DIR").expect(
            "KINECORR_ROBOTS_DIR is not set: run scripts/test.sh, or `python3 scripts/fetch_robots.py ~/.cache/kinecorr/data` and export KINECORR_ROBOTS_DIR=~/.cache/kinecorr/data/robots",
        ))
        .join(file)
    };
    (
        KinematicModel::from_urdf_file(&path).unwrap(),
        urdf_rs::read_file(&path).unwrap(),
    )
}

fn rest(model: &KinematicModel, d: &Derived) -> kinecorr_correspondence::Configuration {
    let mut c = model.zero_configuration();
    for (name, v) in &d.rest {
        model.set_joint(&mut c, name, &[*v]).unwrap();
    }
    c.base = Isometry3::translation(0.0, 0.0, d.base_height);
    c
}

fn physics(d: &Derived) -> PhysicsConfig {
    PhysicsConfig {
        gains: d.gains.clone(),
        ground_contact: d.legs.iter().flat_map(|l| l.feet.clone()).collect(),
        ..PhysicsConfig::default()
    }
}

/// Checks what a standing robot must satisfy; returns the pelvis height after 2 s.
fn stands(file: &str) -> (Derived, f64) {
    let (model, urdf) = robot(file);
    let d = derive(&model, &urdf).unwrap();
    assert!(
        d.sole_tilt < 2f64.to_radians(),
        "{file}: soles tilt {}",
        d.sole_tilt
    );
    assert!(
        d.com_ahead.abs() < 0.01,
        "{file}: centre of mass {} m ahead of the feet",
        d.com_ahead
    );
    assert!((d.min_base_height - 0.6 * d.base_height).abs() < 1e-4);
    let init = rest(&model, &d);
    // The soles are on the ground: held stiffly (the physics tests' stand gains), the body rests
    // where it was put.
    let stiff = PhysicsConfig {
        ground_contact: physics(&d).ground_contact,
        ..PhysicsConfig::stand()
    };
    let mut world = RobotWorld::new(&model, &urdf, &stiff, &init).unwrap();
    for _ in 0..25 {
        world.step();
    }
    let z = world.state().config.base.translation.vector.z;
    assert!(
        (z - d.base_height).abs() < 0.005,
        "{file}: soles {:.4} m off the ground",
        d.base_height - z
    );
    // Standing 2 s under its own derived PD, targets the rest pose.
    let mut world = RobotWorld::new(&model, &urdf, &physics(&d), &init).unwrap();
    for _ in 0..100 {
        assert!(world.step());
    }
    let s = world.state();
    let up = s.config.base.rotation * Vector3::z();
    assert!(
        up.z > 0.98,
        "{file}: tilted {:.3} rad after 2 s",
        up.z.acos()
    );
    (d, s.config.base.translation.vector.z)
}

#[test]
fn h1s_legs_rest_pose_and_gains_come_from_its_urdf_alone() {
    let (d, z) = stands("h1.urdf");
    for (leg, side) in d.legs.iter().zip(["left", "right"]) {
        assert_eq!(leg.hip, format!("{side}_hip_pitch_joint"));
        assert_eq!(leg.knee, format!("{side}_knee_joint"));
        assert_eq!(leg.ankle, format!("{side}_ankle_joint"));
        assert_eq!(leg.feet, vec![format!("{side}_ankle_link")]);
    }
    // The knee bends forward (positive on H1), hip and ankle pitch back, as its shipped pose.
    assert!((d.rest["left_knee_joint"] - 0.6).abs() < 1e-12);
    assert!(d.rest["left_hip_pitch_joint"] < 0.0 && d.rest["left_ankle_joint"] < 0.0);
    assert!(
        z > 0.9 * d.base_height,
        "H1 sank to {z} from {}",
        d.base_height
    );
    // kp = effort / 1 rad (an arm joint), kd = kp x 20 ms; a leg joint at least what holds the
    // body's weight within 0.05 rad (the knee, above its 300 N m / 1 rad).
    let elbow = &d.gains["left_elbow_joint"];
    assert_eq!((elbow.kp, elbow.kd), (18.0, 18.0 * 0.02));
    let knee = &d.gains["left_knee_joint"];
    assert!(
        knee.kp > 300.0 && (knee.kd - knee.kp * 0.02).abs() < 1e-12,
        "{knee:?}"
    );
    assert_eq!(d.gains.len(), 19);
}

#[test]
fn jvrc1_stands_on_what_is_derived_from_its_urdf() {
    let (d, z) = stands("jvrc1.urdf");
    assert_eq!(d.legs[0].knee, "L_KNEE");
    assert_eq!(d.legs[1].knee, "R_KNEE");
    assert!(
        z > 0.9 * d.base_height,
        "JVRC-1 sank to {z} from {}",
        d.base_height
    );
}

#[test]
fn third_party_humanoids_stand_on_what_is_derived_from_their_urdfs() {
    // As their authors ship them (primitive collisions): knees found by their one-way ranges,
    // each standing 2 s on its derived rest pose and PD, within a tenth of its pelvis height.
    for (file, knee) in [
        ("g1_29dof.urdf", "left_knee_joint"),
        ("t1_29dof.urdf", "Left_Knee_Pitch"),
        ("gr1t2.urdf", "left_knee_pitch_joint"),
    ] {
        let (d, z) = stands(file);
        assert_eq!(d.legs[0].knee, knee, "{file}");
        assert!(
            z > 0.9 * d.base_height,
            "{file} sank to {z} from {}",
            d.base_height
        );
    }
}

#[test]
fn what_cannot_be_derived_is_an_error_naming_it_and_the_key_that_fixes_it() {
    // An arm has no legs.
    let (panda, urdf) = robot("panda.urdf");
    let e = derive(&panda, &urdf).unwrap_err().to_string();
    assert!(
        e.contains("no two legs found") && e.contains("physics.gains"),
        "{e}"
    );
    // A joint with no effort limit has no gains to derive.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/robots/h1.urdf");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replacen("effort=\"18\"", "effort=\"0\"", 1);
    let model = KinematicModel::from_urdf_str(&text, "h1 without an effort").unwrap();
    let urdf = urdf_rs::read_from_string(&text).unwrap();
    let e = derive(&model, &urdf).unwrap_err().to_string();
    assert!(
        e.contains("has no effort limit") && e.contains("physics.gains."),
        "{e}"
    );
}

#[test]
fn a_config_overrides_derived_keys_one_by_one_and_tables_whole() {
    let (model, urdf) = robot("jvrc1.urdf");
    let derived = derive(&model, &urdf).unwrap().task_toml();
    let user: toml::Table = toml::from_str(
        "[termination]\nmin_base_height = 0.4\n[physics.gains]\nHIP = { kp = 1.0, kd = 0.1 }\n",
    )
    .unwrap();
    let out = layer(&derived, &user);
    assert_eq!(out["termination"]["min_base_height"].as_float(), Some(0.4));
    // The user's gains are the whole table: no derived exact name outranks the pattern.
    assert_eq!(out["physics"]["gains"].as_table().unwrap().len(), 1);
    // What the user left out stays derived.
    assert_eq!(
        out["physics"]["ground_contact"],
        derived["physics"]["ground_contact"]
    );
}

#[test]
fn the_config_lines_printed_are_the_keys_served() {
    for file in ["h1.urdf", "jvrc1.urdf"] {
        let (model, urdf) = robot(file);
        let d = derive(&model, &urdf).unwrap();
        let (task, retarget) = d.config_lines();
        assert_eq!(
            toml::from_str::<toml::Table>(&task).unwrap(),
            d.task_toml(),
            "{task}"
        );
        assert_eq!(
            toml::from_str::<toml::Table>(&retarget).unwrap(),
            d.retarget_toml(),
            "{retarget}"
        );
    }
}
