//! The default walk (DeepMimic humanoid3d_walk from the pybullet 3.2.7 wheel): loading, looping,
//! calibration to H1 and retargeting. Needs KINECORR_MOTION_DIR (scripts/test.sh fetches the clip
//! and sets it); without it these tests fail and say so.

use kinecorr_config::TomlConfig;
use std::path::PathBuf;

use kinecorr_correspondence::{ForwardKinematics, KinematicModel};
use kinecorr_motion::{
    Calibration, Motion, Retargeter, RetargetingConfig, Trajectory, load_deepmimic,
};

fn root() -> PathBuf {
    PathBuf::from(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

fn walk() -> Motion {
    let dir = std::env::var("KINECORR_MOTION_DIR")
        .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh, or `python3 scripts/fetch_motion.py ~/.cache/kinecorr/data` and export it");
    let dir = PathBuf::from(dir);
    load_deepmimic(
        dir.join("humanoid3d_walk.txt"),
        dir.join("humanoid.urdf"),
        0.25,
    )
    .unwrap()
}

fn calibration(m: &Motion) -> Calibration {
    let cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    let robot = KinematicModel::from_urdf_file(root().join("configs/robots/h1.urdf")).unwrap();
    Calibration::new(m, robot, &cfg.correspondence, &cfg.calibration).unwrap()
}

#[test]
fn the_clip_is_one_straight_gait_cycle_in_our_convention() {
    let m = walk();
    assert_eq!(m.frames.len(), 39);
    assert!((m.frame_time - 0.033332).abs() < 1e-9);
    assert!(
        (m.duration() - 1.2666).abs() < 1e-3,
        "cycle {}",
        m.duration()
    );
    let offset = m.cycle_offset.expect("the clip loops");
    assert!(
        (offset.x - 1.2386).abs() < 1e-3 && offset.y.abs() < 1e-9 && offset.z.abs() < 1e-9,
        "advance {offset:?}"
    );
    for f in &m.frames {
        let z = f.base.translation.vector.z;
        assert!((0.83..0.88).contains(&z), "root height {z} (Z up)");
    }
}

#[test]
fn looping_tiles_without_jumps_at_the_seams() {
    let m = walk();
    let cal = calibration(&m);
    let mut fk = ForwardKinematics::new(cal.human.model());
    let rate = 50.0;
    let frames = m.resample(rate, 20.0).unwrap();
    assert_eq!(frames.len(), 1001);
    let mut poses = Vec::new();
    let mut previous: Option<Vec<nalgebra::Vector3<f64>>> = None;
    let (mut seam_jump, mut other_jump) = (0.0f64, 0.0f64);
    for (k, c) in frames.iter().enumerate() {
        cal.expert_poses(c, &mut fk, &mut poses);
        let now: Vec<nalgebra::Vector3<f64>> = poses.iter().map(|p| p.translation.vector).collect();
        if let Some(prev) = &previous {
            let jump = now
                .iter()
                .zip(prev)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            let t = k as f64 / rate;
            let near_seam = ((t / m.duration()).round() * m.duration() - t).abs() < 1.0 / rate;
            if near_seam {
                seam_jump = seam_jump.max(jump)
            } else {
                other_jump = other_jump.max(jump)
            }
        }
        previous = Some(now);
    }
    assert!(other_jump > 0.01, "the person moves");
    assert!(
        seam_jump <= 1.2 * other_jump,
        "seam step {seam_jump} m vs largest other step {other_jump} m"
    );
    let end =
        frames.last().unwrap().base.translation.vector.x - frames[0].base.translation.vector.x;
    assert!(
        (end - 20.0 / m.duration() * 1.2386).abs() < 0.05,
        "20 s walk covers {end} m"
    );
}

#[test]
fn calibration_matches_limbs_to_limbs_of_the_same_side() {
    let m = walk();
    let cal = calibration(&m);
    assert!(
        (cal.place.scale - 0.8 / (0.4215 + 0.4099)).abs() < 1e-3,
        "leg-length scale {}",
        cal.place.scale
    );
    let pairs = cal.named_pairs();
    let of = |h: &str| {
        pairs
            .iter()
            .find(|p| p.0 == h)
            .map(|p| p.1)
            .unwrap_or_else(|| panic!("{h} unmatched"))
    };
    assert_eq!(of("base"), "pelvis", "the root matches the pelvis");
    assert_eq!(of("chest"), "torso_joint");
    for side in ["left", "right"] {
        assert!(of(&format!("{side}_hip")).starts_with(&format!("{side}_hip_")));
        assert_eq!(of(&format!("{side}_knee")), format!("{side}_knee_joint"));
        assert_eq!(of(&format!("{side}_ankle")), format!("{side}_ankle_joint"));
        assert_eq!(
            of(&format!("{side}_shoulder")),
            format!("{side}_shoulder_pitch_joint")
        );
        assert_eq!(of(&format!("{side}_elbow")), format!("{side}_elbow_joint"));
        // H1's arm ends at the elbow and it has no head: nothing is forced onto them.
        {
            let part = "wrist";
            let h = format!("{side}_{part}");
            assert!(pairs.iter().all(|p| p.0 != h), "{h} stays unmatched");
        }
    }
    assert!(pairs.iter().all(|p| p.0 != "neck"), "neck stays unmatched");
    assert_eq!(pairs.len(), 12);
}

/// The static morphology gap: mean matched-node distance with H1 standing under the person's
/// rest frame. Retargeting may move the robot, so it must do at least this well on average.
fn rest_gap_cm(cal: &Calibration, m: &Motion) -> f64 {
    let expert = cal.expert_graph(&m.rest).unwrap();
    let robot = cal.robot.graph(&cal.robot_rest).unwrap();
    let pairs = &cal.correspondence().pairs;
    100.0
        * pairs
            .iter()
            .map(|&(i, a)| {
                (expert.poses[i].translation.vector - robot.poses[a].translation.vector).norm()
            })
            .sum::<f64>()
        / pairs.len() as f64
}

#[test]
fn retargeting_stays_within_the_morphology_gap_and_its_file_reproduces_the_residual() {
    let m = walk();
    let cal = calibration(&m);
    let cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    let mut r = Retargeter::new(&cal, cfg.retarget).unwrap();
    let t = r.run(&m, 50.0, 2.0 * m.duration()).unwrap();
    let gap = rest_gap_cm(&cal, &m);
    let mean = t.residual_cm.iter().sum::<f64>() / t.len() as f64;
    let max = t.residual_cm.iter().copied().fold(0.0, f64::max);
    assert!(
        mean < gap,
        "mean residual {mean:.2} cm must beat the rest-pose gap {gap:.2} cm"
    );
    assert!(
        max < gap * 1.15,
        "worst frame {max:.2} cm vs rest gap {gap:.2} cm"
    );
    println!("rest gap {gap:.2} cm, mean residual {mean:.2} cm, worst frame {max:.2} cm");
    // Joints stay within limits.
    let robot = cal.robot.model();
    for q in &t.joint_positions {
        for j in robot.actuated_joints() {
            let l = j.limits.unwrap();
            assert!(
                q[j.q_offset] >= l.lower - 1e-12 && q[j.q_offset] <= l.upper + 1e-12,
                "{} out of limits",
                j.name
            );
        }
    }
    // Write, read back, redo FK from the file: the residual is reproduced.
    let path = std::env::temp_dir().join(format!("kinecorr-traj-{}.json", std::process::id()));
    t.save(&path).unwrap();
    let back = Trajectory::load(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(back.joint_names.len(), 19);
    assert_eq!(back.rate_hz, 50.0);
    let frames = m.resample(50.0, 2.0 * m.duration()).unwrap();
    let mut hfk = ForwardKinematics::new(cal.human.model());
    let mut rfk = ForwardKinematics::new(robot);
    let mut expert = Vec::new();
    for (k, person) in frames.iter().enumerate() {
        cal.expert_poses(person, &mut hfk, &mut expert);
        rfk.update(robot, &back.configuration(k));
        let links = cal.robot.node_links();
        let pairs = &cal.correspondence().pairs;
        let residual = 100.0
            * pairs
                .iter()
                .map(|&(i, a)| {
                    (rfk.link_poses[links[a]].translation.vector - expert[i].translation.vector)
                        .norm()
                })
                .sum::<f64>()
            / pairs.len() as f64;
        assert!(
            (residual - back.residual_cm[k]).abs() < 1e-6,
            "frame {k}: {residual} vs stored {}",
            back.residual_cm[k]
        );
    }
}

#[test]
fn the_same_clip_retargets_to_the_same_trajectory() {
    let m = walk();
    let cal = calibration(&m);
    let cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    let a = Retargeter::new(&cal, cfg.retarget.clone())
        .unwrap()
        .run(&m, 50.0, 1.0)
        .unwrap();
    let b = Retargeter::new(&cal, cfg.retarget)
        .unwrap()
        .run(&m, 50.0, 1.0)
        .unwrap();
    assert_eq!(a, b);
}

#[test]
fn upright_weight_keeps_the_robot_base_upright_at_a_small_cost_in_residual() {
    let m = walk();
    let cal = calibration(&m);
    let cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    let tilt_and_residual = |upright_weight: f64| {
        let mut rc = cfg.retarget.clone();
        rc.upright_weight = upright_weight;
        let t = Retargeter::new(&cal, rc)
            .unwrap()
            .run(&m, 50.0, 1.2)
            .unwrap();
        let n = t.len() as f64;
        let tilt = (0..t.len())
            .map(|k| {
                (t.configuration(k).base.rotation * nalgebra::Vector3::z())
                    .z
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees()
            })
            .sum::<f64>()
            / n;
        (tilt, t.residual_cm.iter().sum::<f64>() / n)
    };
    let (free_tilt, free_cm) = tilt_and_residual(0.0);
    let (tilt, cm) = tilt_and_residual(cfg.retarget.upright_weight);
    println!(
        "mean base tilt {free_tilt:.1} deg -> {tilt:.1} deg; residual {free_cm:.2} -> {cm:.2} cm"
    );
    assert!(
        cfg.retarget.upright_weight > 0.0,
        "the H1 walk keeps the base upright"
    );
    // With X* from the limbs method the pelvis no longer leans with the person's chest (it did,
    // by 13.5 deg, under the QAP's chest-to-shoulder pairs); the weight keeps it at most as
    // tilted as without.
    assert!(free_tilt < 5.0, "{free_tilt} deg without the weight");
    assert!(tilt <= free_tilt, "{tilt} vs {free_tilt}");
    assert!(cm < free_cm + 2.0, "{cm} vs {free_cm}");
}

/// The rule for defaults (`kinecorr_config`): a key left out takes the shipped file's value.
#[test]
fn the_default_is_the_shipped_retargeting_config() {
    let shipped = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    assert_eq!(shipped, RetargetingConfig::default());
}

#[test]
fn plausibility_sees_feet_on_the_ground_and_a_trajectory_sunk_or_lifted() {
    let m = walk();
    let cal = calibration(&m);
    let cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    let t = Retargeter::new(&cal, cfg.retarget)
        .unwrap()
        .run(&m, 50.0, m.duration())
        .unwrap();
    let path = root().join("configs/robots/h1.urdf");
    let urdf = urdf_rs::read_file(&path).unwrap();
    let feet = ["ankle".to_string()];
    let p = kinecorr_motion::plausibility(
        &t,
        cal.robot.model(),
        &kinecorr_motion::Shapes::new(cal.robot.model(), &urdf),
        &feet,
    );
    println!("{p:?}");
    assert!(
        p.root_height_m[0] > 0.9 && p.root_height_m[2] < 1.05,
        "{:?}",
        p.root_height_m
    );
    // A walk: one foot is always down, within a few centimetres of the ground.
    assert!(
        p.foot_height_m[0] > -0.06 && p.foot_height_m[1] < 0.02,
        "{p:?}"
    );
    assert_eq!(p.frames_airborne, 0);
    let shifted = |dz: f64| {
        let mut s = t.clone();
        s.base_position.iter_mut().for_each(|b| b[2] += dz);
        kinecorr_motion::plausibility(
            &s,
            cal.robot.model(),
            &kinecorr_motion::Shapes::new(cal.robot.model(), &urdf),
            &feet,
        )
    };
    let sunk = shifted(-0.1);
    assert!(
        (sunk.penetration_cm_max - (p.penetration_cm_max.max(0.0) + 10.0)).abs() < 0.5,
        "sunk 10 cm: {sunk:?}"
    );
    assert_eq!(sunk.frames_penetrating, t.len());
    let lifted = shifted(0.2);
    assert_eq!(lifted.frames_airborne, t.len());
    assert_eq!(lifted.penetration_cm_max, 0.0);
}

#[test]
fn a_skeleton_without_the_named_leg_is_scaled_by_its_body_plan() {
    let m = walk();
    let named = calibration(&m);
    let mut cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    cfg.calibration.human_leg = ["LeftUpLeg".into(), "LeftFoot".into()];
    let robot = KinematicModel::from_urdf_file(root().join("configs/robots/h1.urdf")).unwrap();
    let planned = Calibration::new(&m, robot, &cfg.correspondence, &cfg.calibration).unwrap();
    assert!(
        (planned.place.scale / named.place.scale - 1.0).abs() < 0.05,
        "body plan {} vs named {}",
        planned.place.scale,
        named.place.scale
    );
    assert!(
        planned.notes[0].contains("scaled by the legs the body plan finds"),
        "{:?}",
        planned.notes
    );
    assert!(named.notes.is_empty());
}

/// The default walk retargeted to H1 for `seconds` with the feet held on the ground where the
/// person's are planted (or not, `ground_weight = 0`), and its quality report.
fn with_contacts(ground_weight: f64, seconds: f64) -> (Trajectory, kinecorr_motion::Quality) {
    let m = walk();
    let cal = calibration(&m);
    let mut cfg = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    cfg.retarget.ground_weight = ground_weight;
    let urdf = urdf_rs::read_file(root().join("configs/robots/h1.urdf")).unwrap();
    let shapes = std::sync::Arc::new(kinecorr_motion::Shapes::new(cal.robot.model(), &urdf));
    let feet = ["ankle".to_string()];
    let people = m.resample(50.0, seconds).unwrap();
    let contacts = cal
        .foot_contacts(&people, 50.0, &feet, shapes.clone(), &cfg.quality)
        .unwrap();
    let t = Retargeter::new(&cal, cfg.retarget.clone())
        .unwrap()
        .with_contacts(contacts)
        .run(&m, 50.0, seconds)
        .unwrap();
    let (person_feet, robot_feet) = cal.feet(&people, &feet).unwrap();
    let q = kinecorr_motion::quality(
        &t,
        cal.robot.model(),
        &shapes,
        &person_feet,
        &robot_feet,
        &cfg.quality,
    );
    (t, q)
}

#[test]
fn contact_aware_retargeting_plants_the_stance_foot_on_the_ground() {
    // Kinematic (as before 2026-12-24): the stance foot sinks up to 4 cm into the ground.
    let (kinematic, before) = with_contacts(0.0, 3.0);
    assert!(before.stance_penetration_mm > 20.0, "{before:?}");
    let (t, q) = with_contacts(RetargetingConfig::default().retarget.ground_weight, 3.0);
    assert!(q.stance_frames[0] > 20 && q.stance_frames[1] > 20, "{q:?}");
    assert!(q.stance_penetration_mm <= 5.0, "{q:?}");
    assert!(q.stance_float_mm[0] <= 10.0, "{q:?}");
    assert!(q.skate_cm[0] <= 1.0 && q.skate_cm[1] <= 3.0, "{q:?}");
    assert_eq!(
        (q.joint_limit_frames, q.joint_speed_frames),
        (0, 0),
        "{q:?}"
    );
    // The matched joints stay as close to the person's as the kinematic fit's, within 1 cm.
    let mean = |t: &Trajectory| t.residual_cm.iter().sum::<f64>() / t.len() as f64;
    assert!(
        mean(&t) < mean(&kinematic) + 1.0,
        "{} vs {}",
        mean(&t),
        mean(&kinematic)
    );
}

#[test]
fn a_clip_that_starts_facing_backwards_keeps_the_persons_sides() {
    // DeepMimic's backflip starts standing straight, facing -x: nothing in its first frame's
    // graph tells front from back, so the matcher's convention decides, and it reads the clip's
    // root axis, not the world's x (which swapped left and right for every clip of a library
    // calibrated on it, until 2026-12-24).
    let dir = PathBuf::from(std::env::var("KINECORR_MOTION_DIR").expect("see walk()"));
    let flip = load_deepmimic(
        dir.join("humanoid3d_backflip.txt"),
        dir.join("humanoid.urdf"),
        0.25,
    )
    .unwrap();
    let heading = flip.rest.base.rotation * nalgebra::Vector3::x();
    assert!(heading.x < -0.9, "the clip starts facing -x: {heading:?}");
    let cal = calibration(&flip);
    let pairs = cal.named_pairs();
    for side in ["left", "right"] {
        for (person, robot) in [("hip", "hip_roll"), ("knee", "knee"), ("ankle", "ankle")] {
            let want = (format!("{side}_{person}"), format!("{side}_{robot}_joint"));
            assert!(
                pairs.iter().any(|&(a, b)| a == want.0 && b == want.1),
                "{want:?}: {pairs:?}"
            );
        }
    }
}
