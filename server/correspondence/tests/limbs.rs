//! The default `limbs` method on the project's skeleton and robot: semantically right pairs by
//! name, mirror symmetry, independence of node order and names, the sensor-frame rule, and the
//! tree matcher for graphs that are not humanoids.

mod common;

use std::collections::BTreeSet;
use std::path::PathBuf;

use kinecorr_correspondence::{
    CorrespondenceConfig, Embodiment, EmbodimentGraph, GraphConfig, KinematicModel, Matcher, Method,
};

fn root() -> PathBuf {
    PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

fn rest_graph(file: &str) -> EmbodimentGraph {
    let model = KinematicModel::from_urdf_file(root().join("configs/robots").join(file)).unwrap();
    let e = Embodiment::new(model, &GraphConfig::default()).unwrap();
    e.graph(&e.model().zero_configuration()).unwrap()
}

fn solve(e: &EmbodimentGraph, l: &EmbodimentGraph) -> Vec<(usize, usize)> {
    let r = Matcher::new(CorrespondenceConfig::default())
        .solve(e, l)
        .unwrap();
    assert_eq!(r.method, Method::Limbs, "{:?}", r.notes);
    r.correspondence.pairs
}

#[test]
fn the_figure_1_pair_matches_body_part_to_body_part() {
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let mut got = common::named(&human, &h1, &solve(&human, &h1));
    // A person has one hip node where H1 has three (yaw, roll, pitch within 12 cm): any of
    // them on the same side is the hip.
    for s in ["left", "right"] {
        let hip = got
            .iter()
            .find(|p| p.0 == format!("{s}_hip"))
            .cloned()
            .expect("hip matched");
        assert!(hip.1.starts_with(&format!("{s}_hip_")), "{hip:?}");
        got.remove(&hip);
    }
    let mut want: BTreeSet<(String, String)> = [("pelvis", "pelvis"), ("spine3", "torso_joint")]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    for s in ["left", "right"] {
        for (a, b) in [
            ("knee", "knee_joint"),
            ("ankle", "ankle_joint"),
            ("collar", "shoulder_pitch_joint"),
            ("shoulder", "shoulder_roll_joint"),
            ("elbow", "elbow_joint"),
        ] {
            want.insert((format!("{s}_{a}"), format!("{s}_{b}")));
        }
    }
    assert_eq!(got, want);
}

fn mirror_name(n: &str) -> String {
    if let Some(r) = n.strip_prefix("left_") {
        format!("right_{r}")
    } else if let Some(r) = n.strip_prefix("right_") {
        format!("left_{r}")
    } else {
        n.to_string()
    }
}

#[test]
fn a_symmetric_person_and_robot_give_a_mirror_symmetric_correspondence() {
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let got = common::named(&human, &h1, &solve(&human, &h1));
    let mirrored: BTreeSet<_> = got
        .iter()
        .map(|(a, b)| (mirror_name(a), mirror_name(b)))
        .collect();
    assert_eq!(got, mirrored);
    // And geometrically: mirroring both bodies (y -> -y) mirrors X*.
    let flip = |g: &EmbodimentGraph| {
        let mut f = g.clone();
        for p in &mut f.poses {
            p.translation.vector.y = -p.translation.vector.y;
        }
        f
    };
    let flipped = common::named(&human, &h1, &solve(&flip(&human), &flip(&h1)));
    let expected: BTreeSet<_> = got
        .iter()
        .map(|(a, b)| (mirror_name(a), mirror_name(b)))
        .collect();
    assert_eq!(flipped, expected);
}

#[test]
fn node_order_and_names_do_not_change_the_correspondence() {
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let base = solve(&human, &h1);
    let mut rng = common::rng(3);
    for _ in 0..20 {
        // Shuffle every node but the root (node 0 is the root by construction) and rename all.
        let shuffle = |rng: &mut _, g: &EmbodimentGraph| {
            let rest = common::permutation(rng, g.len() - 1);
            let perm: Vec<usize> = std::iter::once(0)
                .chain(rest.iter().map(|&k| k + 1))
                .collect();
            let mut p = common::permuted(rng, g, &perm, 0.0);
            let names = (0..g.len()).map(|k| format!("j{k}")).collect();
            p.topology = std::sync::Arc::new(
                kinecorr_correspondence::GraphTopology::new(names, p.topology.edges.clone())
                    .unwrap(),
            );
            (p, perm)
        };
        let (he, pe) = shuffle(&mut rng, &human);
        let (hl, pl) = shuffle(&mut rng, &h1);
        let mut back: Vec<(usize, usize)> = solve(&he, &hl)
            .iter()
            .map(|&(i, a)| {
                let i0 = pe.iter().position(|&k| k == i).unwrap();
                let a0 = pl.iter().position(|&k| k == a).unwrap();
                (i0, a0)
            })
            .collect();
        back.sort_unstable();
        assert_eq!(back, base);
    }
}

#[test]
fn a_light_fixed_leaf_frame_is_no_node_and_a_heavy_one_is() {
    let text = std::fs::read_to_string(root().join("configs/robots/h1.urdf")).unwrap();
    let with = |mass: f64| {
        let extra = format!(
            r#"<link name="probe"><inertial><mass value="{mass}"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="probe_joint" type="fixed"><parent link="pelvis"/><child link="probe"/><origin xyz="0 0 -0.3"/></joint></robot>"#
        );
        let urdf = text.replacen("</robot>", &extra, 1);
        let model = KinematicModel::from_urdf_str(&urdf, "h1 + probe").unwrap();
        Embodiment::new(model, &GraphConfig::default()).unwrap()
    };
    let light = with(0.005);
    assert!(!light.topology().names.iter().any(|n| n == "probe_joint"));
    let heavy = with(2.0);
    assert!(heavy.topology().names.iter().any(|n| n == "probe_joint"));
    // The light frame changes nothing; X* is the same as without it.
    let g = light.graph(&light.model().zero_configuration()).unwrap();
    let h1 = rest_graph("h1.urdf");
    let human = rest_graph("human24.urdf");
    assert_eq!(
        common::named(&human, &g, &solve(&human, &g)),
        common::named(&human, &h1, &solve(&human, &h1))
    );
}

#[test]
fn graphs_that_are_not_humanoids_are_matched_as_trees_and_say_why() {
    let mut rng = common::rng(1);
    let a = common::random_tree(&mut rng, 4);
    let r = Matcher::new(CorrespondenceConfig::default())
        .solve(&a, &a)
        .unwrap();
    assert_eq!(r.method, Method::Tree);
    assert!(
        r.notes.iter().any(|n| n.contains("matched as trees")),
        "{:?}",
        r.notes
    );
    // A body against itself: every node with itself.
    assert_eq!(
        r.correspondence.pairs,
        (0..4).map(|i| (i, i)).collect::<Vec<_>>()
    );
}

#[test]
fn the_reported_objective_is_the_papers_under_the_same_k() {
    use kinecorr_correspondence::Affinity;
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let cfg = CorrespondenceConfig::default();
    let r = Matcher::new(cfg.clone()).solve(&human, &h1).unwrap();
    let mut cols = vec![usize::MAX; human.len()];
    for &(i, a) in &r.correspondence.pairs {
        cols[i] = a;
    }
    let full = Affinity::new(&human, &h1, &cfg.affinity, &cfg.distance).objective_assignment(&cols);
    assert!(
        (r.objective - full).abs() < 1e-9 * full.max(1.0),
        "{} vs {full}",
        r.objective
    );
    assert!(r.objective > 0.0);
}

/// The graph turned by `yaw` about the vertical through the world origin, and shifted.
fn turned(g: &EmbodimentGraph, yaw: f64, shift: [f64; 2]) -> EmbodimentGraph {
    let turn = nalgebra::Isometry3::new(
        nalgebra::Vector3::new(shift[0], shift[1], 0.0),
        nalgebra::Vector3::z() * yaw,
    );
    let mut t = g.clone();
    for p in &mut t.poses {
        *p = turn * *p;
    }
    t
}

#[test]
fn turning_either_description_about_the_vertical_does_not_change_the_correspondence() {
    use rand::RngExt;
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let base = solve(&human, &h1);
    let mut rng = common::rng(11);
    // The person's toes say where forward is: any turn of the person gives the same X*.
    for _ in 0..20 {
        let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let shift = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        assert_eq!(
            solve(&turned(&human, yaw, shift), &h1),
            base,
            "person turned {yaw:.3} rad"
        );
    }
    // A person facing -x (a mocap subject at its first frame) and one at a right angle.
    for yaw in [
        std::f64::consts::PI,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
    ] {
        assert_eq!(
            solve(&turned(&human, yaw, [0.0, 0.0]), &h1),
            base,
            "person turned {yaw:.3} rad"
        );
    }
}

#[test]
fn a_biped_standing_straight_legged_is_read_by_its_knee_ranges_whichever_way_it_faces() {
    use rand::RngExt;
    // H1 stands with straight knees and ends at the ankles: its mirror legs give the lateral
    // axis, and its knees' ranges (folding the shin back) give its front, so no note is needed
    // and either body may be turned any way.
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let r = Matcher::new(CorrespondenceConfig::default())
        .solve(&human, &h1)
        .unwrap();
    assert!(
        !r.notes.iter().any(|n| n.contains("forward:")),
        "{:?}",
        r.notes
    );
    let base = solve(&human, &h1);
    let mut rng = common::rng(12);
    for _ in 0..20 {
        let a = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let b = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        assert_eq!(
            solve(&turned(&human, a, [1.0, 0.0]), &turned(&h1, b, [0.5, -1.0])),
            base,
            "person turned {a:.3}, H1 turned {b:.3} rad"
        );
    }
}

#[test]
fn a_robot_whose_graph_shows_no_front_follows_its_x_axis_and_says_so() {
    use rand::RngExt;
    // The same H1 without joint ranges (as a description with no limits): nothing in its rest
    // pose tells front from back, so the side of its +x is taken as front, and said.
    let (human, mut h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let mut top = (*h1.topology).clone();
    top.folds = vec![None; top.len()];
    h1.topology = std::sync::Arc::new(top);
    let r = Matcher::new(CorrespondenceConfig::default())
        .solve(&human, &h1)
        .unwrap();
    assert!(
        r.notes
            .iter()
            .any(|n| n.starts_with("learner: forward: mirror limbs give the lateral axis")),
        "{:?}",
        r.notes
    );
    assert!(
        !r.notes.iter().any(|n| n.starts_with("expert: forward:")),
        "{:?}",
        r.notes
    );
    // Its +x is its root's, which turns with it: any turn keeps its sides, with the person
    // turned any way at once (until 2026-12-24 the world's x was taken, so a half turn
    // swapped them).
    let base = solve(&human, &h1);
    assert_eq!(base, solve(&human, &rest_graph("h1.urdf")));
    let mut rng = common::rng(12);
    for _ in 0..20 {
        let a = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let b = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        assert_eq!(
            solve(&turned(&human, a, [1.0, 0.0]), &turned(&h1, b, [0.5, -1.0])),
            base,
            "person turned {a:.3}, H1 turned {b:.3} rad"
        );
    }
    // The root's axis alone turned half a turn swaps its sides: the convention decides, and
    // says so.
    let mut backwards = h1.clone();
    backwards.poses[0].rotation = nalgebra::UnitQuaternion::from_axis_angle(
        &nalgebra::Vector3::z_axis(),
        std::f64::consts::PI,
    ) * backwards.poses[0].rotation;
    assert_ne!(solve(&human, &backwards), base);
}

#[test]
fn the_same_skeleton_in_centimetres_and_in_metres_gives_the_same_correspondence() {
    let (human, h1) = (rest_graph("human24.urdf"), rest_graph("h1.urdf"));
    let mut cm = human.clone();
    for p in &mut cm.poses {
        p.translation.vector *= 100.0;
    }
    assert_eq!(solve(&cm, &h1), solve(&human, &h1));
}

#[test]
fn a_compound_joint_pairs_axis_for_axis_whether_its_axes_meet_or_spread_along_the_bone() {
    // H1's shoulder yaw sits 13 cm down the upper arm; a robot whose three shoulder axes meet
    // at one point (JVRC-1 builds its shoulder so) has its yaw at the shoulder. The leftover
    // yaw on both chains lies between two pairs (the shoulder's and the elbow's), so it pairs.
    let h1 = rest_graph("h1.urdf");
    let mut met = h1.clone();
    let names = &h1.topology.names;
    let at = |n: &str| names.iter().position(|x| x == n).unwrap();
    for s in ["left", "right"] {
        let pitch = met.poses[at(&format!("{s}_shoulder_pitch_joint"))].translation;
        for axis in ["roll", "yaw"] {
            met.poses[at(&format!("{s}_shoulder_{axis}_joint"))].translation = pitch;
        }
    }
    let got = common::named(&h1, &met, &solve(&h1, &met));
    for s in ["left", "right"] {
        for axis in ["pitch", "roll", "yaw"] {
            let n = format!("{s}_shoulder_{axis}_joint");
            assert!(got.contains(&(n.clone(), n.clone())), "{n}: {got:?}");
        }
    }
    assert_eq!(got.len(), h1.len(), "every node pairs with itself: {got:?}");
    // Turned off (`interior_slacks = 1`), the spread yaw finds no partner within the slack.
    let mut cfg = CorrespondenceConfig::default();
    cfg.limbs.interior_slacks = 1.0;
    let r = Matcher::new(cfg).solve(&h1, &met).unwrap();
    let off = common::named(&h1, &met, &r.correspondence.pairs);
    assert!(
        !off.iter().any(|p| p.0 == "left_shoulder_yaw_joint"),
        "{off:?}"
    );
}

#[test]
fn three_hip_axes_at_the_pelvis_pair_with_three_spread_down_the_thigh() {
    // T1 and G1 build their hips so: two axes at the pelvis, the third down the thigh. H1's three
    // sit near the pelvis (its yaw 4 cm behind the other two). Of the two pairs within the
    // slack, H1's roll and pitch sit nearer the learner's top two axes than its yaw and roll
    // do; pairing them so leaves one axis over on each side and no pair between them.
    let h1 = rest_graph("h1.urdf");
    let mut spread = h1.clone();
    let names = &h1.topology.names;
    let at = |n: &str| names.iter().position(|x| x == n).unwrap();
    for s in ["left", "right"] {
        let roll = spread.poses[at(&format!("{s}_hip_roll_joint"))].translation;
        spread.poses[at(&format!("{s}_hip_yaw_joint"))].translation = roll;
        spread.poses[at(&format!("{s}_hip_pitch_joint"))]
            .translation
            .vector
            .z -= 0.12;
    }
    let got = common::named(&h1, &spread, &solve(&h1, &spread));
    assert_eq!(got.len(), h1.len(), "every node pairs with itself: {got:?}");
    assert!(got.iter().all(|(a, b)| a == b), "{got:?}");
    // With the compound joint's pairs weighing nothing (`interior_weight = 0`, as before
    // 2026-12-24), the nearer two win and each hip yaw is left over.
    let mut cfg = CorrespondenceConfig::default();
    cfg.limbs.interior_weight = 0.0;
    let r = Matcher::new(cfg).solve(&h1, &spread).unwrap();
    let off = common::named(&h1, &spread, &r.correspondence.pairs);
    assert!(!off.iter().any(|p| p.0 == "left_hip_yaw_joint"), "{off:?}");
}

#[test]
fn a_hand_pairs_with_a_hand_and_an_arm_that_ends_at_its_wrist_keeps_its_wrist() {
    // The person against itself without hands (T1's arms end in a wrist roll): the arm was
    // measured to its last node, so the hand at the end of one took the wrist at the end of
    // the other. Hands are measured apart now.
    let person = rest_graph("human24.urdf");
    let model = KinematicModel::from_urdf_file(root().join("configs/robots/human24.urdf")).unwrap();
    let graph = GraphConfig {
        exclude: vec!["left_hand".into(), "right_hand".into()],
        ..GraphConfig::default()
    };
    let e = Embodiment::new(model, &graph).unwrap();
    let handless = e.graph(&e.model().zero_configuration()).unwrap();
    let named = common::named(&person, &handless, &solve(&person, &handless));
    for side in ["left", "right"] {
        for part in ["shoulder", "elbow", "wrist"] {
            let n = format!("{side}_{part}");
            assert!(named.contains(&(n.clone(), n.clone())), "{n}: {named:?}");
        }
        let hand = format!("{side}_hand");
        assert!(!named.iter().any(|(a, _)| *a == hand), "{named:?}");
    }
}

#[test]
fn fingers_pair_with_fingers_whatever_the_arm_pose() {
    // The person with a thumb beside each hand (two rigid links forward of the hand axis: a
    // moving thumb would make the light hand body beside it an attachment, folded), against itself with its arms raised sideways into a T-pose: each hand is matched
    // in a frame where its forearm points up, so the thumbs go to the thumbs.
    let text = std::fs::read_to_string(root().join("configs/robots/human24.urdf")).unwrap();
    let mut extra = String::new();
    for side in ["left", "right"] {
        extra.push_str(&format!(
            r#"<link name="{side}_thumb_link"><inertial><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
<link name="{side}_thumb_tip_link"><inertial><mass value="0.02"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="{side}_thumb" type="fixed"><parent link="{side}_hand_link"/><child link="{side}_thumb_link"/><origin xyz="0.03 0 -0.02"/></joint>
<joint name="{side}_thumb_tip" type="fixed"><parent link="{side}_thumb_link"/><child link="{side}_thumb_tip_link"/><origin xyz="0.02 0 -0.03"/></joint>
"#
        ));
    }
    let urdf = text.replacen("</robot>", &format!("{extra}</robot>"), 1);
    let model = KinematicModel::from_urdf_str(&urdf, "human24 + thumbs").unwrap();
    let e = Embodiment::new(model, &GraphConfig::default()).unwrap();
    let rest = e.graph(&e.model().zero_configuration()).unwrap();
    let mut t_pose = e.model().zero_configuration();
    let half = std::f64::consts::FRAC_PI_2;
    e.model()
        .set_joint(&mut t_pose, "left_shoulder", &[half, 0.0, 0.0])
        .unwrap();
    e.model()
        .set_joint(&mut t_pose, "right_shoulder", &[-half, 0.0, 0.0])
        .unwrap();
    let raised = e.graph(&t_pose).unwrap();
    let named = common::named(&rest, &raised, &solve(&rest, &raised));
    for side in ["left", "right"] {
        for part in ["wrist", "hand", "thumb", "thumb_tip"] {
            let n = format!("{side}_{part}");
            assert!(named.contains(&(n.clone(), n.clone())), "{n}: {named:?}");
        }
    }
}
