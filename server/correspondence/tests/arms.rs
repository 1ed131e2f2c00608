//! Serial arms: the Panda leads, the UR10e follows. X* pairs base with base, shoulder with
//! shoulder, elbow with elbow, wrists with wrists and hand with tool, whatever the pose, with no
//! exclude list; the fingers past the Panda's hand and one of its seven joints stay unmatched.

use kinecorr_correspondence::limbs::arm_chain;
use std::sync::Arc;

use kinecorr_correspondence::{
    Configuration, CorrespondenceConfig, Embodiment, EmbodimentGraph, GraphTopology, Matcher,
};
use nalgebra::{Isometry3, Vector3};

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
        .join("../..")
}

fn arm(file: &str) -> Embodiment {
    let model = kinecorr_correspondence::KinematicModel::from_urdf_file(
        root().join("configs/robots").join(file),
    )
    .unwrap();
    Embodiment::new(model, &CorrespondenceConfig::default().graph).unwrap()
}

fn pose(e: &Embodiment, q: &[f64]) -> Configuration {
    let mut c = e.model().zero_configuration();
    c.q[..q.len()].copy_from_slice(q);
    c
}

fn named(panda: &Embodiment, ur: &Embodiment, qp: &[f64], qu: &[f64]) -> Vec<(String, String)> {
    let mut m = Matcher::new(CorrespondenceConfig::default());
    let r = m
        .solve(
            &panda.graph(&pose(panda, qp)).unwrap(),
            &ur.graph(&pose(ur, qu)).unwrap(),
        )
        .unwrap();
    let (a, b) = (&panda.topology().names, &ur.topology().names);
    r.correspondence
        .pairs
        .iter()
        .map(|&(i, j)| (a[i].clone(), b[j].clone()))
        .collect()
}

#[test]
#[allow(clippy::approx_constant)] // the home poses as published (arms.md)
fn panda_to_ur10e_pairs_each_part_with_its_counterpart_at_any_pose() {
    let (panda, ur) = (arm("panda.urdf"), arm("ur10e.urdf"));
    // The hand behind the massless flange frame is a node; the fingers hang from it.
    assert!(
        panda
            .topology()
            .names
            .contains(&"panda_hand_joint".to_string())
    );
    let chain: Vec<&str> = arm_chain(&panda.graph(&pose(&panda, &[])).unwrap())
        .unwrap()
        .iter()
        .map(|&i| panda.topology().names[i].as_str())
        .collect();
    assert_eq!(
        chain.last(),
        Some(&"panda_hand_joint"),
        "fingers are past the tool"
    );
    let home_panda = [0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853];
    let home_ur = [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0];
    let at_zero = named(&panda, &ur, &[], &[]);
    let at_home = named(&panda, &ur, &home_panda, &home_ur);
    assert_eq!(
        at_zero, at_home,
        "the arm matcher does not depend on the pose"
    );
    let partner = |ur_node: &str| {
        at_zero
            .iter()
            .find(|p| p.1 == ur_node)
            .map(|p| p.0.as_str())
            .unwrap_or("unmatched")
    };
    assert_eq!(partner("base_link"), "panda_link0");
    assert_eq!(partner("shoulder_pan_joint"), "panda_joint1");
    assert_eq!(partner("shoulder_lift_joint"), "panda_joint2");
    // The Panda's third joint frame sits where its upper arm ends (its fourth 8 cm on): both
    // are elbow joints; the UR10e has one.
    assert!(["panda_joint3", "panda_joint4"].contains(&partner("elbow_joint")));
    assert_eq!(partner("wrist_1_joint"), "panda_joint5");
    assert_eq!(partner("wrist_2_joint"), "panda_joint6");
    assert_eq!(partner("wrist_3_joint"), "panda_joint7");
    assert_eq!(partner("flange-tool0"), "panda_hand_joint");
    assert_eq!(
        at_zero.len(),
        8,
        "every UR10e node is matched, one Panda joint is not"
    );
    assert!(at_zero.iter().all(|p| !p.0.contains("finger")));
}

#[test]
fn branched_graphs_are_not_arms() {
    let h1 = kinecorr_correspondence::KinematicModel::from_urdf_file(
        root().join("configs/robots/h1.urdf"),
    )
    .unwrap();
    let h1 = Embodiment::new(h1, &CorrespondenceConfig::default().graph).unwrap();
    let err = arm_chain(&h1.graph(&h1.model().zero_configuration()).unwrap()).unwrap_err();
    assert!(err.0.contains("not a serial arm"), "{}", err.0);
}

#[test]
fn a_hand_is_not_paired_with_a_wrist_joint() {
    // The UR10e without its tool body ends at its third wrist joint. The Panda's chain is
    // pinned at its last joint, not its hand: the hand stays unmatched rather than take the
    // wrist joint from the Panda's seventh.
    let panda = arm("panda.urdf");
    let mut graph = CorrespondenceConfig::default().graph;
    graph.exclude = vec!["flange-tool0".into()];
    let model = kinecorr_correspondence::KinematicModel::from_urdf_file(
        root().join("configs/robots/ur10e.urdf"),
    )
    .unwrap();
    let bare = Embodiment::new(model, &graph).unwrap();
    let pairs = named(&panda, &bare, &[], &[]);
    assert!(
        pairs.contains(&("panda_joint7".into(), "wrist_3_joint".into())),
        "{pairs:?}"
    );
    assert!(
        !pairs.iter().any(|(a, _)| a == "panda_hand_joint"),
        "{pairs:?}"
    );
}

#[test]
fn fingers_pair_with_fingers_whether_they_hang_from_a_hand_or_from_the_last_joint() {
    // A Kinova's fingers branch from its last joint; a Panda's from a hand body past its last
    // joint. The Panda against itself with its hand folded into the last joint stands for the
    // pair: the ends below the pinned last joints are matched as trees, so the fingers pair
    // (they were never matched, being past the chain's tool) and the hand finds nothing.
    let panda = arm("panda.urdf");
    let model = kinecorr_correspondence::KinematicModel::from_urdf_file(
        root().join("configs/robots/panda.urdf"),
    )
    .unwrap();
    let mut graph = CorrespondenceConfig::default().graph;
    graph.exclude = vec!["panda_hand_joint".into()];
    let handless = Embodiment::new(model, &graph).unwrap();
    let got = named(&panda, &handless, &[], &[]);
    let fingers: Vec<_> = got.iter().filter(|p| p.0.contains("finger")).collect();
    assert_eq!(fingers.len(), 2, "{got:?}");
    assert!(fingers.iter().all(|p| p.1.contains("finger")), "{got:?}");
    assert!(!got.iter().any(|p| p.0 == "panda_hand_joint"), "{got:?}");
    for j in 1..=7 {
        let n = format!("panda_joint{j}");
        assert!(got.contains(&(n.clone(), n)), "{got:?}");
    }
}

/// `arm`'s graph at rest mounted on a four-legged trunk, as example-robot-data's ANYmal carries
/// its Kinova: trunk, a support, a mounting block and the arm's own base at the block (fixed
/// frames), the arm's nodes under the names `mounted_<name>`.
fn on_legs(arm: &EmbodimentGraph) -> EmbodimentGraph {
    let mut names = vec!["trunk".to_string()];
    let mut at = vec![Vector3::zeros()];
    let mut edges = Vec::new();
    let mut fixed = vec![false];
    let mut push = |name: String, parent: usize, p: Vector3<f64>, is_fixed: bool| {
        edges.push([parent, names.len()]);
        names.push(name);
        at.push(p);
        fixed.push(is_fixed);
        names.len() - 1
    };
    for (k, (x, y)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .into_iter()
        .enumerate()
    {
        let haa = push(
            format!("haa{k}"),
            0,
            Vector3::new(0.28 * x, 0.12 * y, 0.0),
            false,
        );
        let hfe = push(
            format!("hfe{k}"),
            haa,
            Vector3::new(0.34 * x, 0.16 * y, 0.0),
            false,
        );
        let kfe = push(
            format!("kfe{k}"),
            hfe,
            Vector3::new(0.34 * x, 0.27 * y, -0.25),
            false,
        );
        push(
            format!("foot{k}"),
            kfe,
            Vector3::new(0.44 * x, 0.25 * y, -0.57),
            true,
        );
    }
    let mount = Vector3::new(0.31, 0.0, 0.06);
    let support = push("support".into(), 0, Vector3::new(0.27, 0.0, 0.07), true);
    let block = push("block".into(), support, mount, true);
    let offset = block + 1;
    let origin = arm.poses[0].translation.vector;
    for (i, name) in arm.topology.names.iter().enumerate() {
        let parent = arm
            .topology
            .edges
            .iter()
            .find(|e| e[1] == i)
            .map_or(block, |e| e[0] + offset);
        let p = arm.poses[i].translation.vector - origin + mount;
        push(
            format!("mounted_{name}"),
            parent,
            p,
            i == 0 || arm.topology.fixed[i],
        );
    }
    let mut topology = GraphTopology::new(names, edges).unwrap();
    topology.fixed = fixed;
    let n = topology.names.len();
    topology.ranged = (0..n)
        .map(|i| i >= offset && arm.topology.ranged[i - offset])
        .collect();
    topology.folds = (0..n)
        .map(|i| {
            if i >= offset {
                arm.topology.folds[i - offset]
            } else {
                None
            }
        })
        .collect();
    let poses = at
        .iter()
        .map(|p| Isometry3::translation(p.x, p.y, p.z))
        .collect();
    EmbodimentGraph::new(Arc::new(topology), poses)
}

#[test]
fn an_arm_on_a_legged_base_pairs_as_the_arm_alone_does() {
    let (panda, ur) = (arm("panda.urdf"), arm("ur10e.urdf"));
    let (gp, gu) = (
        panda.graph(&pose(&panda, &[])).unwrap(),
        ur.graph(&pose(&ur, &[])).unwrap(),
    );
    let mounted = on_legs(&gp);
    let solve = |a: &EmbodimentGraph, b: &EmbodimentGraph| {
        let r = Matcher::new(CorrespondenceConfig::default())
            .solve(a, b)
            .unwrap();
        let pairs: Vec<(String, String)> = r
            .correspondence
            .pairs
            .iter()
            .map(|&(i, j)| (a.topology.names[i].clone(), b.topology.names[j].clone()))
            .collect();
        (pairs, r.notes)
    };
    // The Panda against itself on legs: every node with its copy, the base with the arm's own
    // base frame (not the mounting block at the same point), the legs unmatched.
    let (pairs, notes) = solve(&gp, &mounted);
    let expected: Vec<(String, String)> = gp
        .topology
        .names
        .iter()
        .map(|n| (n.clone(), format!("mounted_{n}")))
        .collect();
    assert_eq!(pairs, expected, "{notes:?}");
    assert!(
        notes
            .iter()
            .any(|n| n.contains("a serial arm against a body that carries one"))
    );
    // The UR10e against the mounted Panda, either way round, pairs as against the Panda alone.
    let (alone, _) = solve(&gu, &gp);
    let (on_base, _) = solve(&gu, &mounted);
    let renamed: Vec<(String, String)> = alone
        .iter()
        .map(|(u, p)| (u.clone(), format!("mounted_{p}")))
        .collect();
    assert_eq!(on_base, renamed);
    let (swapped, _) = solve(&mounted, &gu);
    let mut back: Vec<(String, String)> = swapped.into_iter().map(|(p, u)| (u, p)).collect();
    back.sort();
    let mut sorted = renamed.clone();
    sorted.sort();
    assert_eq!(back, sorted);
}
