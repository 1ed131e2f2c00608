//! BVH parsing on fixtures written here: channel orders, End Sites, units, T-pose frames, the
//! convention, and every malformed input the loader must reject by line or joint.

use kinecorr_correspondence::{Embodiment, FixedJointRule, ForwardKinematics, GraphConfig};
use kinecorr_motion::{BvhOptions, UpAxis, parse_bvh};
use nalgebra::{Rotation3, Vector3};

/// A root with two children in a chain; the middle joint's rotation channels in `order`.
fn chain(order: &str, frames: &[&str]) -> String {
    let ch: Vec<String> = order.chars().map(|c| format!("{c}rotation")).collect();
    format!(
        "HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n  JOINT Knee\n  {{\n    OFFSET 0 -10 0\n    CHANNELS 3 {}\n    JOINT Ankle\n    {{\n      OFFSET 0 -10 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n      End Site\n      {{\n        OFFSET 0 0 5\n      }}\n    }}\n  }}\n}}\nMOTION\nFrames: {}\nFrame Time: 0.01\n{}\n",
        ch.join(" "),
        frames.len(),
        frames.join("\n")
    )
}

fn z_up(scale: f64) -> BvhOptions {
    BvhOptions {
        scale: Some(scale),
        tpose_frame: false,
        up: Some(UpAxis::Z),
    }
}

fn node_positions(
    text: &str,
    opts: &BvhOptions,
    rule: FixedJointRule,
) -> Vec<(String, Vector3<f64>)> {
    let m = parse_bvh(text, "<test>", opts).unwrap();
    let e = Embodiment::new(
        m.skeleton.clone(),
        &GraphConfig {
            fixed_joints: rule,
            ..Default::default()
        },
    )
    .unwrap();
    let mut fk = ForwardKinematics::new(e.model());
    fk.update(e.model(), &m.frames[0]);
    e.node_links()
        .iter()
        .zip(&e.topology().names)
        .map(|(&l, n)| (n.clone(), fk.link_poses[l].translation.vector))
        .collect()
}

#[test]
fn every_rotation_channel_order_is_applied_in_the_listed_order() {
    let (a, b, c) = (30.0f64, -50.0f64, 70.0f64);
    for order in ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"] {
        let text = chain(order, &[&format!("0 0 0 0 0 0 {a} {b} {c} 0 0 0")]);
        let pos = node_positions(&text, &z_up(1.0), FixedJointRule::FoldAll);
        let axis = |ch: char| match ch {
            'X' => Vector3::x_axis(),
            'Y' => Vector3::y_axis(),
            _ => Vector3::z_axis(),
        };
        let angles = [a, b, c];
        let mut r = Rotation3::identity();
        for (k, ch) in order.chars().enumerate() {
            r *= Rotation3::from_axis_angle(&axis(ch), angles[k].to_radians());
        }
        let expected_ankle = Vector3::new(0.0, -10.0, 0.0) + r * Vector3::new(0.0, -10.0, 0.0);
        let ankle = pos.iter().find(|(n, _)| n == "Ankle").unwrap().1;
        assert!(
            (ankle - expected_ankle).norm() < 1e-9,
            "{order}: {ankle:?} vs {expected_ankle:?}"
        );
    }
}

#[test]
fn end_sites_are_massless_leaves_folded_by_default() {
    let text = chain("ZXY", &["0 0 0 0 0 0 0 0 0 0 0 0"]);
    let folded: Vec<String> = node_positions(&text, &z_up(1.0), FixedJointRule::FoldMassless)
        .into_iter()
        .map(|p| p.0)
        .collect();
    assert_eq!(folded, ["Hips", "Knee", "Ankle"]);
    let kept = node_positions(&text, &z_up(1.0), FixedJointRule::KeepAll);
    assert_eq!(kept.last().unwrap().0, "Ankle_end");
    assert!((kept.last().unwrap().1 - Vector3::new(0.0, -20.0, 5.0)).norm() < 1e-12);
}

#[test]
fn units_scale_offsets_and_root_positions() {
    let text = chain("ZXY", &["100 200 300 0 0 0 0 0 0 0 0 0"]);
    let pos = node_positions(&text, &z_up(0.01), FixedJointRule::FoldAll);
    assert!(
        (pos[0].1 - Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-12,
        "root in metres"
    );
    assert!(
        (pos[2].1 - Vector3::new(1.0, 1.8, 3.0)).norm() < 1e-12,
        "offsets in metres"
    );
}

#[test]
fn a_leading_t_pose_frame_becomes_the_rest_frame() {
    let text = chain(
        "ZXY",
        &[
            "0 0 0 0 0 0 0 0 0 0 0 0",
            "0 0 0 0 0 0 45 0 0 0 0 0",
            "0 0 0 0 0 0 50 0 0 0 0 0",
        ],
    );
    let with = parse_bvh(
        &text,
        "<t>",
        &BvhOptions {
            tpose_frame: true,
            ..z_up(1.0)
        },
    )
    .unwrap();
    assert_eq!(with.frames.len(), 2);
    assert!(with.rest.q.iter().all(|&v| v == 0.0));
    let without = parse_bvh(&text, "<t>", &z_up(1.0)).unwrap();
    assert_eq!(without.frames.len(), 3);
}

#[test]
fn y_up_files_walking_along_z_become_z_up_walking_along_x() {
    // Root rises 0.9 m (Y up) and walks 2 m along +Z.
    let text = chain(
        "ZXY",
        &[
            "0 90 0 0 0 0 0 0 0 0 0 0",
            "0 90 100 0 0 0 0 0 0 0 0 0",
            "0 90 200 0 0 0 0 0 0 0 0 0",
        ],
    );
    let m = parse_bvh(
        &text,
        "<t>",
        &BvhOptions {
            scale: Some(0.01),
            tpose_frame: false,
            up: Some(UpAxis::Y),
        },
    )
    .unwrap();
    let first = m.frames[0].base.translation.vector;
    let last = m.frames[2].base.translation.vector;
    assert!((first.z - 0.9).abs() < 1e-9, "height is z: {first:?}");
    assert!(
        (last - first - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-9,
        "walks along +x: {:?}",
        last - first
    );
    // The leg hangs down (-z) in the new convention.
    let pos = node_positions(
        &text,
        &BvhOptions {
            scale: Some(0.01),
            tpose_frame: false,
            up: Some(UpAxis::Y),
        },
        FixedJointRule::FoldAll,
    );
    assert!(pos[2].1.z < pos[0].1.z - 0.19);
}

fn error(text: &str, opts: &BvhOptions) -> String {
    parse_bvh(text, "walk.bvh", opts).unwrap_err().to_string()
}

#[test]
fn malformed_files_are_rejected_naming_line_or_joint() {
    let good = chain(
        "ZXY",
        &["0 0 0 0 0 0 0 0 0 0 0 0", "0 0 0 0 0 0 0 0 0 0 0 0"],
    );
    let o = z_up(1.0);
    // Truncated: the header announces 2 frames, one is there.
    let cut = good.trim_end().rsplit_once('\n').unwrap().0.to_string();
    let e = error(&cut, &o);
    assert!(e.contains("file ends after 1 of 2 frames"), "{e}");
    // A frame with the wrong number of values.
    let e = error(
        &good.replacen("0 0 0 0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 0 0 0 0\n", 1),
        &o,
    );
    assert!(
        e.starts_with("walk.bvh:24:")
            && e.contains("frame 0 has 11 values; the hierarchy has 12 channels"),
        "{e}"
    );
    // NaN names the joint.
    let e = error(
        &good.replacen(
            "0 0 0 0 0 0 0 0 0 0 0 0\n",
            "0 0 0 0 0 0 0 nan 0 0 0 0\n",
            1,
        ),
        &o,
    );
    assert!(
        e.contains("of joint \"Knee\" is not a finite number"),
        "{e}"
    );
    // Channel count that does not match the listed channels.
    let e = error(
        &good.replace(
            "CHANNELS 3 Zrotation Xrotation Yrotation\n      End",
            "CHANNELS 4 Zrotation Xrotation Yrotation\n      End",
        ),
        &o,
    );
    assert!(
        e.contains("joint \"Ankle\" declares 4 channels but lists 3"),
        "{e}"
    );
    // Zero-length clip.
    let e = error(&good.replace("Frames: 2", "Frames: 0"), &o);
    assert!(e.contains("0 frames: expected at least 1"), "{e}");
    // Scale of zero.
    let e = error(&good, &z_up(0.0));
    assert!(
        e.contains("bvh.scale") && e.contains("expected a finite value > 0"),
        "{e}"
    );
    // Position channels below the root.
    let e = error(
        &good.replace("CHANNELS 3 ZrotationXX", "").replace(
            "CHANNELS 3 Zrotation Xrotation Yrotation\n      End",
            "CHANNELS 3 Xposition Xrotation Yrotation\n      End",
        ),
        &o,
    );
    assert!(e.contains("only the root may translate"), "{e}");
    // Unknown keyword, more data than announced.
    let e = error(&good.replace("JOINT Knee", "JIONT Knee"), &o);
    assert!(e.contains("expected JOINT, End Site or }"), "{e}");
    let e = error(&format!("{good}0 0 0 0 0 0 0 0 0 0 0 0\n"), &o);
    assert!(e.contains("more data after the 2 frames"), "{e}");
    let e = error("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n", &o);
    assert!(
        e.starts_with("walk.bvh:4:") && e.contains("OFFSET x y z"),
        "{e}"
    );
}

/// A standing person 1.78 m tall (feet to head end) in metres times `per_metre` file units, up
/// along `up` ('y' or 'z'), one motion frame.
fn person(per_metre: f64, up: char) -> String {
    let v = |lateral: f64, vertical: f64, forward: f64| {
        let (x, y, z) = match up {
            'y' => (lateral, vertical, forward),
            _ => (lateral, forward, vertical),
        };
        format!(
            "OFFSET {} {} {}",
            x * per_metre,
            y * per_metre,
            z * per_metre
        )
    };
    let leg = |side: &str, s: f64| {
        format!(
            "JOINT {side}Hip\n{{\n{}\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT {side}Knee\n{{\n{}\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT {side}Ankle\n{{\n{}\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{{\n{}\n}}\n}}\n}}\n}}\n",
            v(0.1 * s, 0.0, 0.0),
            v(0.0, -0.45, 0.0),
            v(0.0, -0.45, 0.0),
            v(0.0, -0.08, 0.1)
        )
    };
    format!(
        "HIERARCHY\nROOT Hips\n{{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n{}{}JOINT Chest\n{{\n{}\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{{\n{}\n}}\n}}\n}}\nMOTION\nFrames: 1\nFrame Time: 0.01\n{}\n",
        leg("L", 1.0),
        leg("R", -1.0),
        v(0.0, 0.5, 0.0),
        v(0.0, 0.3, 0.0),
        std::iter::repeat_n("0", 6 + 3 * 7)
            .collect::<Vec<_>>()
            .join(" ")
    )
}

#[test]
fn units_and_up_axis_are_detected_and_said_when_not_given() {
    for (per_metre, unit) in [
        (1.0, "metres"),
        (100.0, "centimetres"),
        (1.0 / 0.0254, "inches"),
        (1.0 / 0.056444, "CMU units"),
        (1000.0, "millimetres"),
    ] {
        for up in ['y', 'z'] {
            let m = parse_bvh(&person(per_metre, up), "p.bvh", &BvhOptions::default()).unwrap();
            let (feet, head) = (
                m.skeleton.link_index("LAnkle").unwrap(),
                m.skeleton.links().len() - 1,
            );
            let mut fk = ForwardKinematics::new(&m.skeleton);
            fk.update(&m.skeleton, &m.frames[0]);
            let height =
                fk.link_poses[head].translation.vector.z - fk.link_poses[feet].translation.vector.z;
            assert!(
                (height - 1.7).abs() < 1e-6,
                "{unit}, {up} up: ankle to head end {height} m, expected 1.7 (z up, metres)"
            );
            assert_eq!(m.notes.len(), 2, "{:?}", m.notes);
            assert!(
                m.notes[0].contains(&format!("assumed {up} up")),
                "{:?}",
                m.notes
            );
            assert!(m.notes[1].contains(unit), "{unit}: {:?}", m.notes);
        }
    }
    // Given, nothing is assumed (and a wrong given unit is the user's to keep).
    let m = parse_bvh(&person(100.0, 'y'), "p.bvh", &z_up(1.0)).unwrap();
    assert!(m.notes.is_empty());
}
