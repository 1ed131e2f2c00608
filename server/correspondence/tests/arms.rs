//! Serial arms: the Panda leads, the UR10e follows. X* pairs base with base, shoulder with
//! shoulder, elbow with elbow, wrists with wrists and hand with tool, whatever the pose, with no
//! exclude list; the fingers past the Panda's hand and one of its seven joints stay unmatched.

use kinecorr_correspondence::limbs::arm_chain;
use kinecorr_correspondence::{Configuration, CorrespondenceConfig, Embodiment, Matcher};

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
