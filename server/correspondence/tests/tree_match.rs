//! The general tree matcher: quadrupeds leg by leg with extra frames left unmatched, a left hand
//! against a right hand matched as mirror images, and X* independent of node order and names.

mod common;

use std::collections::BTreeSet;
use std::sync::Arc;

use kinecorr_correspondence::{
    CorrespondenceConfig, EmbodimentGraph, GraphTopology, Matcher, Method,
};
use nalgebra::{Isometry3, Vector3};

/// A graph from (name, parent, position) rows; the first row is the root.
fn graph(rows: &[(&str, Option<usize>, [f64; 3])]) -> EmbodimentGraph {
    let names = rows.iter().map(|r| r.0.to_string()).collect();
    let edges = rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.1.map(|p| [p, i]))
        .collect();
    let poses = rows
        .iter()
        .map(|r| Isometry3::translation(r.2[0], r.2[1], r.2[2]))
        .collect();
    EmbodimentGraph::new(Arc::new(GraphTopology::new(names, edges).unwrap()), poses)
}

/// A quadruped: legs front/hind, left/right, hip -> thigh -> knee -> foot; `rotors` adds a motor
/// frame beside each hip (go1's rotors); `scale` stretches the body, `leg` the legs.
fn quadruped(scale: f64, leg: f64, rotors: bool) -> EmbodimentGraph {
    let mut rows: Vec<(String, Option<usize>, [f64; 3])> = vec![("base".into(), None, [0.0; 3])];
    for (tag, x, y) in [
        ("FL", 1.0, 1.0),
        ("FR", 1.0, -1.0),
        ("HL", -1.0, 1.0),
        ("HR", -1.0, -1.0),
    ] {
        let (hx, hy) = (0.2 * scale * x, 0.05 * scale * y);
        let hip = rows.len();
        rows.push((format!("{tag}_hip"), Some(0), [hx, hy, 0.0]));
        rows.push((format!("{tag}_thigh"), Some(hip), [hx, hy + 0.08 * y, 0.0]));
        rows.push((
            format!("{tag}_knee"),
            Some(hip + 1),
            [hx, hy + 0.08 * y, -0.2 * leg],
        ));
        rows.push((
            format!("{tag}_foot"),
            Some(hip + 2),
            [hx, hy + 0.08 * y, -0.4 * leg],
        ));
        if rotors {
            rows.push((format!("{tag}_rotor"), Some(0), [hx * 0.6, hy, 0.0]));
        }
    }
    let rows: Vec<(&str, Option<usize>, [f64; 3])> =
        rows.iter().map(|r| (r.0.as_str(), r.1, r.2)).collect();
    graph(&rows)
}

/// A hand: a palm, three parallel fingers and a thumb on the `side` (+1 or -1) of the index.
fn hand(side: f64) -> EmbodimentGraph {
    let mut rows: Vec<(String, Option<usize>, [f64; 3])> = vec![("palm".into(), None, [0.0; 3])];
    for (k, name) in ["index", "middle", "ring"].iter().enumerate() {
        let y = side * 0.04 * (1.0 - k as f64);
        let base = rows.len();
        rows.push((format!("{name}_0"), Some(0), [0.0, y, 0.0]));
        for s in 1..4 {
            let z = [0.0, 0.015, 0.07, 0.11][s];
            rows.push((format!("{name}_{s}"), Some(base + s - 1), [0.0, y, z]));
        }
    }
    let base = rows.len();
    rows.push(("thumb_0".into(), Some(0), [-0.02, side * 0.02, -0.05]));
    for s in 1..4 {
        let t = s as f64;
        rows.push((
            format!("thumb_{s}"),
            Some(base + s - 1),
            [-0.015, side * (0.02 + 0.035 * t), -0.07],
        ));
    }
    let rows: Vec<(&str, Option<usize>, [f64; 3])> =
        rows.iter().map(|r| (r.0.as_str(), r.1, r.2)).collect();
    graph(&rows)
}

fn solve(e: &EmbodimentGraph, l: &EmbodimentGraph) -> kinecorr_correspondence::MatchResult {
    Matcher::new(CorrespondenceConfig::default())
        .solve(e, l)
        .unwrap()
}

#[test]
fn quadrupeds_pair_leg_by_leg_and_leave_motor_frames_unmatched() {
    let a = quadruped(1.0, 1.0, false);
    let b = quadruped(1.6, 1.4, true);
    let r = solve(&a, &b);
    assert_eq!(r.method, Method::Tree, "{:?}", r.notes);
    let pairs = common::named(&a, &b, &r.correspondence.pairs);
    for leg in ["FL", "FR", "HL", "HR"] {
        for part in ["hip", "thigh", "knee", "foot"] {
            let name = format!("{leg}_{part}");
            assert!(
                pairs.contains(&(name.clone(), name.clone())),
                "{name} not paired with its namesake: {pairs:?}"
            );
        }
    }
    assert!(
        pairs.iter().all(|(_, l)| !l.ends_with("rotor")),
        "a motor frame was paired: {pairs:?}"
    );
    assert!(r.notes.iter().any(|n| n.contains("rotor")), "{:?}", r.notes);
    let c = r.confidence.unwrap();
    assert!(c > 0.5 && c <= 1.0, "confidence {c}");
}

#[test]
fn a_left_hand_matches_a_right_hand_finger_by_finger_as_its_mirror() {
    let (left, right) = (hand(1.0), hand(-1.0));
    let r = solve(&left, &right);
    assert_eq!(r.method, Method::Tree);
    let pairs = common::named(&left, &right, &r.correspondence.pairs);
    let same: BTreeSet<(String, String)> = left
        .topology
        .names
        .iter()
        .map(|n| (n.clone(), n.clone()))
        .collect();
    assert_eq!(pairs, same, "{:?}", r.notes);
    assert!(
        r.notes.iter().any(|n| n.contains("mirror image")),
        "{:?}",
        r.notes
    );
    // Two left hands: no mirror.
    let r = solve(&left, &hand(1.0));
    assert!(
        !r.notes.iter().any(|n| n.contains("mirror image")),
        "{:?}",
        r.notes
    );
    assert_eq!(common::named(&left, &left, &r.correspondence.pairs), same);
}

#[test]
fn renamed_and_shuffled_copies_give_the_same_pairs() {
    let mut rng = common::rng(7);
    let a = quadruped(1.0, 1.0, false);
    let b = quadruped(1.3, 1.2, true);
    let want = common::named(&a, &b, &solve(&a, &b).correspondence.pairs);
    for _ in 0..20 {
        // The root stays node 0 (a description's root link), as the loaders produce it.
        let rooted = |mut p: Vec<usize>| {
            let k = p.iter().position(|&x| x == 0).unwrap();
            p.swap(0, k);
            p
        };
        let pa = rooted(common::permutation(&mut rng, a.len()));
        let pb = rooted(common::permutation(&mut rng, b.len()));
        let (sa, sb) = (
            common::permuted(&mut rng, &a, &pa, 0.0),
            common::permuted(&mut rng, &b, &pb, 0.0),
        );
        assert_eq!(
            common::named(&sa, &sb, &solve(&sa, &sb).correspondence.pairs),
            want
        );
    }
}

#[test]
fn a_turned_quadruped_whose_knees_say_nothing_follows_its_description_axes() {
    // Turned half a turn about the vertical, a body with straight legs has no cue of its own for
    // forward: X* follows each description's +x, and the notes say so.
    let a = quadruped(1.0, 1.0, false);
    let mut b = quadruped(1.0, 1.0, false);
    for p in &mut b.poses {
        p.translation.vector = Vector3::new(-p.translation.x, -p.translation.y, p.translation.z);
    }
    let r = solve(&a, &b);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("the side of the description's +x is taken as front")),
        "{:?}",
        r.notes
    );
    let pairs = common::named(&a, &b, &r.correspondence.pairs);
    assert!(
        pairs.contains(&("FL_foot".into(), "HR_foot".into())),
        "{pairs:?}"
    );
}

#[test]
fn a_quadrupeds_lateral_axis_joins_its_left_and_right_legs_not_front_and_hind() {
    // Four legs of one shape at the base: front left pairs with front right (nearest), never
    // with hind left, however the body is turned.
    for yaw in [0.0, 0.7, 2.0] {
        let mut g = quadruped(1.0, 1.0, true);
        let turn = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        for p in &mut g.poses {
            *p = turn * *p;
        }
        let f = kinecorr_correspondence::body_frame::of_graph(&g);
        let left = f.rotation * Vector3::y();
        let truth = turn * Vector3::y();
        assert!(
            left.dot(&truth).abs() > 0.999,
            "yaw {yaw}: left axis {left:?}"
        );
    }
}

#[test]
fn a_body_without_mirror_limbs_matches_its_jittered_copy_node_for_node() {
    // Random trees have sibling branches of similar length by chance; before mirror limbs had to
    // match link by link and be mutually nearest, 1 cm of jitter turned a 150-node tree's frame
    // by half a turn and a sixth of its nodes went to the wrong copy.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    for n in [50, 100, 150] {
        let g = kinecorr_correspondence::synthetic::random_tree(&mut rng, n, 0.05..0.2);
        let mut h = g.clone();
        for p in h.poses.iter_mut().skip(1) {
            p.translation.vector += Vector3::from_fn(|_, _| rng.random_range(-0.01..0.01));
        }
        let m = kinecorr_correspondence::tree_match::match_trees(&g, &h, &Default::default());
        let right = m.pairs.iter().filter(|p| p.0 == p.1).count();
        assert_eq!(right, n, "{n} nodes: a jittered copy matches node for node");
    }
}

/// A legless upper body: a chest, a head and two arms straight out sideways, shoulder ->
/// elbow -> wrist -> hand; `jaws` adds a gripper base and two 10 cm jaws past each hand.
fn upper_body(jaws: bool) -> EmbodimentGraph {
    let mut rows: Vec<(String, Option<usize>, [f64; 3])> = vec![("chest".into(), None, [0.0; 3])];
    rows.push(("head".into(), Some(0), [0.0, 0.0, 0.3]));
    for (side, y) in [("left", 1.0), ("right", -1.0)] {
        let top = rows.len();
        for (k, (part, at)) in [
            ("shoulder", 0.2),
            ("elbow", 0.5),
            ("wrist", 0.75),
            ("hand", 0.83),
        ]
        .iter()
        .enumerate()
        {
            let parent = if k == 0 { 0 } else { top + k - 1 };
            rows.push((format!("{side}_{part}"), Some(parent), [0.0, y * at, 0.1]));
        }
        if jaws {
            let hand = rows.len() - 1;
            rows.push((format!("{side}_gripper"), Some(hand), [0.0, y * 0.86, 0.1]));
            for dz in [0.03, -0.03] {
                rows.push((
                    format!("{side}_jaw"),
                    Some(hand + 1),
                    [0.0, y * 0.96, 0.1 + dz],
                ));
            }
        }
    }
    let rows: Vec<(&str, Option<usize>, [f64; 3])> =
        rows.iter().map(|r| (r.0.as_str(), r.1, r.2)).collect();
    graph(&rows)
}

/// The tree matcher's pairs of two upper bodies by name, after checking that each arm's
/// shoulder, elbow and wrist pair with their namesakes.
fn arms_pair_joint_for_joint(
    person: &EmbodimentGraph,
    robot: &EmbodimentGraph,
) -> BTreeSet<(String, String)> {
    let m = kinecorr_correspondence::tree_match::match_trees(person, robot, &Default::default());
    let named = common::named(person, robot, &m.pairs);
    for side in ["left", "right"] {
        for part in ["shoulder", "elbow", "wrist"] {
            let n = format!("{side}_{part}");
            assert!(named.contains(&(n.clone(), n.clone())), "{n}: {named:?}");
        }
    }
    named
}

#[test]
fn a_grippers_jaws_do_not_lengthen_its_arm() {
    // Measured along the arm to the jaws' tips, the robot's elbow and wrist sat at other places
    // than the person's; past a fan of short branches the limb counts as ended.
    let (person, robot) = (upper_body(false), upper_body(true));
    let named = arms_pair_joint_for_joint(&person, &robot);
    assert!(
        !named.iter().any(|(_, b)| b.ends_with("_jaw")),
        "the jaws have no counterpart: {named:?}"
    );
}

#[test]
fn a_folding_elbow_pairs_with_a_folding_elbow_not_with_a_roll_beside_it() {
    // DeepMimic's elbow folds one way (0 to 3.14 rad); Baxter's e1 does too, its forearm roll
    // w0 beside it has a symmetric range and sits nearer the person's elbow by arc alone.
    let arm = |rows: &[(&str, f64, bool)]| {
        let mut names = vec!["chest".to_string()];
        let mut edges = Vec::new();
        let mut poses = vec![Isometry3::identity()];
        for (k, (name, at, _)) in rows.iter().enumerate() {
            names.push(name.to_string());
            edges.push([k, k + 1]);
            poses.push(Isometry3::translation(0.0, *at, 0.0));
        }
        let mut t = GraphTopology::new(names, edges).unwrap();
        for (k, (_, _, folds)) in rows.iter().enumerate() {
            t.ranged[k + 1] = true;
            t.folds[k + 1] = folds.then(Vector3::z);
        }
        EmbodimentGraph::new(Arc::new(t), poses)
    };
    let person = arm(&[
        ("shoulder", 0.2, false),
        ("elbow", 0.5, true),
        ("wrist", 0.75, false),
        ("hand", 0.83, false),
    ]);
    let robot = arm(&[
        ("shoulder", 0.2, false),
        ("elbow", 0.42, true),
        ("roll", 0.52, false),
        ("wrist", 0.75, false),
        ("hand", 0.83, false),
    ]);
    let m = kinecorr_correspondence::tree_match::match_trees(&person, &robot, &Default::default());
    let of = |name: &str| {
        let i = person
            .topology
            .names
            .iter()
            .position(|n| n == name)
            .unwrap();
        m.pairs
            .iter()
            .find(|p| p.0 == i)
            .map(|p| robot.topology.names[p.1].clone())
    };
    assert_eq!(of("elbow").as_deref(), Some("elbow"), "{:?}", m.pairs);
    assert_eq!(of("wrist").as_deref(), Some("wrist"), "{:?}", m.pairs);
}

/// `g` with the nodes whose names end in one of `suffixes` marked as fixed joints.
fn with_fixed(g: &EmbodimentGraph, suffixes: &[&str]) -> EmbodimentGraph {
    let mut topology = (*g.topology).clone();
    topology.fixed = topology
        .names
        .iter()
        .map(|n| suffixes.iter().any(|s| n.ends_with(s)))
        .collect();
    EmbodimentGraph::new(Arc::new(topology), g.poses.clone())
}

#[test]
fn a_wrist_that_ends_its_arm_pairs_with_a_wrist_not_with_a_hand_body() {
    // DeepMimic's arm ends in a fixed wrist body on a forearm as long as its upper arm; Baxter's
    // in a short rigid hand and a gripper past its last wrist joint. Measured to the gripper,
    // the robot's arm ended where the person's wrist does; a short rigid end is a hand now,
    // past its limb's end, so the wrist pairs with the wrist and the hand with nothing.
    let full = upper_body(false);
    let keep: Vec<usize> = (0..full.len())
        .filter(|&i| !full.topology.names[i].ends_with("_hand"))
        .collect();
    let rows: Vec<(&str, Option<usize>, [f64; 3])> = keep
        .iter()
        .map(|&i| {
            let parent = full.topology.edges.iter().find(|e| e[1] == i).map(|e| {
                keep.iter()
                    .position(|&k| k == e[0])
                    .expect("parents are kept")
            });
            let p = full.poses[i].translation.vector;
            (full.topology.names[i].as_str(), parent, [p.x, p.y, p.z])
        })
        .collect();
    let person = with_fixed(&graph(&rows), &["_wrist"]);
    let robot = with_fixed(&upper_body(true), &["_hand", "_gripper", "_jaw"]);
    let named = arms_pair_joint_for_joint(&person, &robot);
    assert!(
        !named
            .iter()
            .any(|(_, b)| b.ends_with("_hand") || b.ends_with("_gripper")),
        "the hand and gripper have no counterpart: {named:?}"
    );
}

/// A person (legs, spine, arms down) and a robot on a wheeled base (four short casters, a torso,
/// long arms held forward), as PR2 against a person.
fn person_and_wheeled_robot() -> (EmbodimentGraph, EmbodimentGraph) {
    let mut person: Vec<(String, Option<usize>, [f64; 3])> =
        vec![("pelvis".into(), None, [0.0, 0.0, 1.0])];
    let mut robot: Vec<(String, Option<usize>, [f64; 3])> =
        vec![("base".into(), None, [0.0, 0.0, 0.05])];
    let chain = |rows: &mut Vec<(String, Option<usize>, [f64; 3])>,
                 from: usize,
                 links: &[(&str, [f64; 3])]| {
        let mut parent = from;
        for (name, at) in links {
            rows.push((name.to_string(), Some(parent), *at));
            parent = rows.len() - 1;
        }
        parent
    };
    for (side, y) in [("left", 1.0), ("right", -1.0)] {
        let leg = [
            ("hip", [0.0, 0.1 * y, 0.93]),
            ("knee", [0.0, 0.1 * y, 0.5]),
            ("ankle", [0.0, 0.1 * y, 0.08]),
            ("foot", [0.12, 0.1 * y, 0.02]),
        ];
        let named: Vec<(String, [f64; 3])> = leg
            .iter()
            .map(|(p, at)| (format!("{side}_{p}"), *at))
            .collect();
        let rows: Vec<(&str, [f64; 3])> = named.iter().map(|(n, a)| (n.as_str(), *a)).collect();
        chain(&mut person, 0, &rows);
    }
    let chest = chain(
        &mut person,
        0,
        &[("spine", [0.0, 0.0, 1.2]), ("chest", [0.0, 0.0, 1.45])],
    );
    chain(&mut person, chest, &[("head", [0.0, 0.0, 1.7])]);
    for (x, y) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let caster = format!("caster_{x}_{y}");
        let wheel = format!("wheel_{x}_{y}");
        chain(
            &mut robot,
            0,
            &[
                (&caster, [0.22 * x, 0.22 * y, 0.08]),
                (&wheel, [0.22 * x, 0.27 * y, 0.08]),
            ],
        );
    }
    let torso = chain(&mut robot, 0, &[("torso", [-0.05, 0.0, 0.8])]);
    chain(&mut robot, torso, &[("head", [0.0, 0.0, 1.15])]);
    for (side, y) in [("left", 1.0), ("right", -1.0)] {
        // The robot's arms are longer than the person's, as PR2's (1 m to the wrist).
        let arm = |z0: f64, forward: bool| {
            let at = |d: f64| {
                if forward {
                    [1.3 * d, 0.19 * y, z0]
                } else {
                    [0.0, 0.18 * y, z0 - d]
                }
            };
            [
                (format!("{side}_shoulder"), at(0.0)),
                (format!("{side}_elbow"), at(0.3)),
                (format!("{side}_wrist"), at(0.55)),
                (format!("{side}_hand"), at(0.63)),
            ]
        };
        let p = arm(1.42, false);
        let r = arm(0.8, true);
        chain(
            &mut person,
            chest,
            &p.each_ref().map(|(n, a)| (n.as_str(), *a)),
        );
        chain(
            &mut robot,
            torso,
            &r.each_ref().map(|(n, a)| (n.as_str(), *a)),
        );
    }
    let graph_of = |rows: &[(String, Option<usize>, [f64; 3])]| {
        let rows: Vec<(&str, Option<usize>, [f64; 3])> =
            rows.iter().map(|r| (r.0.as_str(), r.1, r.2)).collect();
        graph(&rows)
    };
    (graph_of(&person), graph_of(&robot))
}

#[test]
fn a_persons_legs_do_not_pair_with_a_wheeled_bases_casters() {
    // The casters leave the base about as differently from the legs as arms held forward from
    // arms hanging down, so directions alone cannot tell; their lengths against their bodies
    // can (a leg about one body size, a caster a third).
    let (person, robot) = person_and_wheeled_robot();
    let on_casters = |cfg: &kinecorr_correspondence::tree_match::TreeConfig| {
        let m = kinecorr_correspondence::tree_match::match_trees(&person, &robot, cfg);
        let named = common::named(&person, &robot, &m.pairs);
        for side in ["left", "right"] {
            for part in ["elbow", "wrist"] {
                let n = format!("{side}_{part}");
                assert!(named.contains(&(n.clone(), n.clone())), "{n}: {named:?}");
            }
        }
        named
            .into_iter()
            .filter(|(_, b)| b.starts_with("caster") || b.starts_with("wheel"))
            .collect::<Vec<_>>()
    };
    let default = Default::default();
    assert_eq!(on_casters(&default), Vec::<(String, String)>::new());
    let blind = kinecorr_correspondence::tree_match::TreeConfig {
        reach_weight: 0.0,
        ..default
    };
    assert!(
        !on_casters(&blind).is_empty(),
        "without the reach term the legs took the casters"
    );
}

/// `graph` with the named nodes' joints fixed.
fn graph_with_fixed(rows: &[(&str, Option<usize>, [f64; 3])], fixed: &[&str]) -> EmbodimentGraph {
    let g = graph(rows);
    let mut t = (*g.topology).clone();
    for (i, name) in t.names.clone().iter().enumerate() {
        t.fixed[i] = fixed.contains(&name.as_str());
    }
    EmbodimentGraph::new(Arc::new(t), g.poses.clone())
}

#[test]
fn an_arm_on_a_legged_base_pairs_joint_for_joint_with_another_arm() {
    // A Kinova on an ANYmal (example-robot-data's anymal-kinova, positions from its rest pose)
    // against a Z1 alone (z1.urdf's rest pose): the Kinova hangs from the trunk by a support and
    // a mounting block, fixed frames with the arm below them. Paired with the Z1's first two
    // joints, they shifted every joint after them.
    let kinova = [
        ("j1", [0.3142, 0.0, 0.2163]),
        ("j2", [0.3126, 0.0, 0.3350]),
        ("j3", [0.3126, 0.0, -0.0750]),
        ("j4", [0.3240, 0.0, 0.1323]),
        ("j5", [0.3240, 0.0, 0.2361]),
        ("j6", [0.3240, 0.0, 0.1323]),
    ];
    let mut on_base: Vec<(&str, Option<usize>, [f64; 3])> = vec![("trunk", None, [0.0; 3])];
    for (x, y) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let top = on_base.len();
        on_base.push(("haa", Some(0), [0.277 * x, 0.116 * y, 0.0]));
        on_base.push(("hfe", Some(top), [0.3405 * x, 0.157 * y, 0.0]));
        on_base.push(("kfe", Some(top + 1), [0.3405 * x, 0.266 * y, -0.25]));
        on_base.push(("foot", Some(top + 2), [0.4405 * x, 0.246 * y, -0.5713]));
    }
    let mount = on_base.len();
    on_base.push(("support", Some(0), [0.2692, 0.0, 0.0671]));
    on_base.push(("block", Some(mount), [0.3142, 0.0, 0.0595]));
    on_base.push(("arm_base", Some(mount + 1), [0.3142, 0.0, 0.0595]));
    for (name, at) in kinova {
        on_base.push((name, Some(on_base.len() - 1), at));
    }
    let z1 = [
        ("world", None, [0.0, 0.0, 0.0]),
        ("j1", Some(0), [0.0, 0.0, 0.0585]),
        ("j2", Some(1), [0.0, 0.0, 0.1035]),
        ("j3", Some(2), [-0.35, 0.0, 0.1035]),
        ("j4", Some(3), [-0.132, 0.0, 0.1605]),
        ("j5", Some(4), [-0.062, 0.0, 0.1605]),
        ("j6", Some(5), [-0.0128, 0.0, 0.1605]),
        ("stator", Some(6), [0.0382, 0.0, 0.1605]),
        ("gripper", Some(7), [0.0872, 0.0, 0.1605]),
    ];
    let (alone, on_base) = (
        graph_with_fixed(&z1, &["stator"]),
        graph_with_fixed(&on_base, &["support", "block", "arm_base"]),
    );
    let pairs = |cfg: &kinecorr_correspondence::tree_match::TreeConfig| {
        let m = kinecorr_correspondence::tree_match::match_trees(&alone, &on_base, cfg);
        m.pairs
            .iter()
            .map(|&(a, b)| {
                (
                    alone.topology.names[a].clone(),
                    on_base.topology.names[b].clone(),
                )
            })
            .collect::<BTreeSet<_>>()
    };
    let first_four = |got: &BTreeSet<(String, String)>| {
        ["j1", "j2", "j3", "j4"]
            .iter()
            .all(|n| got.contains(&(n.to_string(), n.to_string())))
    };
    let default = Default::default();
    let got = pairs(&default);
    assert!(first_four(&got), "{got:?}");
    // (The top pair is free: the Z1's root may pair with a frame above the Kinova's base.)
    let blind = kinecorr_correspondence::tree_match::TreeConfig {
        frame_weight: 0.0,
        ..default
    };
    let shifted = pairs(&blind);
    assert!(
        !first_four(&shifted),
        "without the frame term the joints shifted: {shifted:?}"
    );
}

#[test]
fn a_persons_wrist_pairs_with_a_grippers_wrist_not_with_its_jaws() {
    // A person (legs, spine, arms down, a hand past each wrist) against a PR2-like robot on a
    // wheeled base (positions from example-robot-data's PR2 at rest: arms held forward, a palm
    // frame at the wrist and two jaws of two joints each past it). The jaws lie past the arm's
    // reach, near its end along it, as the person's wrist does.
    let mut person: Vec<(&str, Option<usize>, [f64; 3])> = vec![
        ("pelvis", None, [0.0, 0.0, 0.9]),
        ("chest", Some(0), [0.0, 0.0, 1.3]),
    ];
    for y in [1.0, -1.0] {
        let top = person.len();
        person.push(("collar", Some(1), [0.0, 0.07 * y, 1.35]));
        person.push(("shoulder", Some(top), [0.0, 0.19 * y, 1.34]));
        person.push(("elbow", Some(top + 1), [0.0, 0.19 * y, 1.07]));
        person.push(("wrist", Some(top + 2), [0.0, 0.19 * y, 0.82]));
        person.push(("hand", Some(top + 3), [0.0, 0.19 * y, 0.74]));
        person.push(("hip", Some(0), [0.0, 0.1 * y, 0.9]));
        person.push(("knee", Some(top + 5), [0.0, 0.1 * y, 0.5]));
        person.push(("ankle", Some(top + 6), [0.0, 0.1 * y, 0.1]));
    }
    let mut robot: Vec<(&str, Option<usize>, [f64; 3])> = vec![
        ("base", None, [0.0, 0.0, 0.0]),
        ("torso", Some(0), [-0.05, 0.0, 0.79]),
    ];
    for (x, y) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let top = robot.len();
        robot.push(("caster", Some(0), [0.22 * x, 0.22 * y, 0.03]));
        robot.push(("wheel", Some(top), [0.22 * x, 0.27 * y, 0.08]));
    }
    for y in [1.0, -1.0] {
        let top = robot.len();
        robot.push(("shoulder", Some(1), [-0.05, 0.19 * y, 0.79]));
        robot.push(("shoulder_lift", Some(top), [0.05, 0.19 * y, 0.79]));
        robot.push(("elbow", Some(top + 1), [0.45, 0.19 * y, 0.79]));
        robot.push(("wrist", Some(top + 2), [0.77, 0.19 * y, 0.79]));
        robot.push(("palm", Some(top + 3), [0.77, 0.19 * y, 0.79]));
        for s in [1.0, -1.0] {
            let jaw = robot.len();
            robot.push(("finger", Some(top + 4), [0.85, 0.19 * y + 0.01 * s, 0.79]));
            robot.push(("finger_tip", Some(jaw), [0.94, 0.19 * y + 0.015 * s, 0.79]));
        }
    }
    let (person, robot) = (
        graph_with_fixed(&person, &["hand"]),
        graph_with_fixed(&robot, &["palm"]),
    );
    let partners = |cfg: &kinecorr_correspondence::tree_match::TreeConfig| {
        let m = kinecorr_correspondence::tree_match::match_trees(&person, &robot, cfg);
        m.pairs
            .iter()
            .filter(|&&(a, _)| person.topology.names[a] == "wrist")
            .map(|&(_, b)| robot.topology.names[b].clone())
            .collect::<Vec<_>>()
    };
    let default = Default::default();
    assert_eq!(partners(&default), ["wrist", "wrist"]);
    let blind = kinecorr_correspondence::tree_match::TreeConfig {
        end_weight: 0.0,
        ..default
    };
    let got = partners(&blind);
    assert!(
        got.iter().any(|n| n.starts_with("finger")),
        "without the end term a wrist took a jaw: {got:?}"
    );
}
