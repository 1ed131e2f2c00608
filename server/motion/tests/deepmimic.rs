//! DeepMimic motions that do not fit their skeleton, or are malformed, are rejected by name.

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::deepmimic::parse_deepmimic;

/// A humanoid-shaped skeleton of our own with the DeepMimic joint names; `skip` leaves one out.
fn skeleton(skip: &str) -> KinematicModel {
    let mut links = String::from(
        "<link name=\"root\"><inertial><mass value=\"6\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n",
    );
    let mut joints = String::new();
    let spec = [
        ("chest", "root", "spherical"),
        ("neck", "chest", "spherical"),
        ("right_hip", "root", "spherical"),
        ("right_knee", "right_hip", "revolute"),
        ("right_ankle", "right_knee", "spherical"),
        ("right_shoulder", "chest", "spherical"),
        ("right_elbow", "right_shoulder", "revolute"),
        ("left_hip", "root", "spherical"),
        ("left_knee", "left_hip", "revolute"),
        ("left_ankle", "left_knee", "spherical"),
        ("left_shoulder", "chest", "spherical"),
        ("left_elbow", "left_shoulder", "revolute"),
    ];
    for (name, parent, kind) in spec {
        if name == skip {
            continue;
        }
        links.push_str(&format!("<link name=\"{name}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n"));
        let extra = if kind == "revolute" {
            "<axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>"
        } else {
            ""
        };
        joints.push_str(&format!("<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{name}\"/><origin xyz=\"0 -0.2 0\"/>{extra}</joint>\n"));
    }
    KinematicModel::from_urdf_str(
        &format!("<robot name=\"mini\">{links}{joints}</robot>"),
        "<mini>",
    )
    .unwrap()
}

fn frame(dt: f64) -> Vec<f64> {
    let mut f = vec![dt, 0.0, 0.85, 0.0, 1.0, 0.0, 0.0, 0.0];
    for n in [4, 4, 4, 1, 4, 4, 1, 4, 1, 4, 4, 1] {
        f.extend(if n == 4 {
            vec![1.0, 0.0, 0.0, 0.0]
        } else {
            vec![0.1]
        });
    }
    f
}

fn text(frames: &[Vec<f64>]) -> String {
    serde_json::json!({"Loop": "wrap", "Frames": frames}).to_string()
}

#[test]
fn a_well_formed_clip_loads() {
    let m = parse_deepmimic(
        &text(&[frame(0.1), frame(0.1), frame(0.0)]),
        "walk.txt",
        skeleton(""),
    )
    .unwrap();
    assert_eq!(m.frames.len(), 3);
    assert!((m.frame_time - 0.1).abs() < 1e-12);
}

#[test]
fn bad_clips_are_rejected_by_name() {
    let err = |t: &str, s: &str| {
        parse_deepmimic(t, "walk.txt", skeleton(s))
            .unwrap_err()
            .to_string()
    };
    let e = err(&text(&[frame(0.1), frame(0.0)]), "neck");
    assert!(
        e.contains("the motion's joint \"neck\" is not in the skeleton"),
        "{e}"
    );
    let mut short = frame(0.1);
    short.pop();
    let e = err(&text(&[short]), "");
    assert!(
        e.contains("frame 0 has 43 values; the skeleton's layout needs 44"),
        "{e}"
    );
    let e = err(&text(&[]), "");
    assert!(e.contains("no frames"), "{e}");
    // (Unevenly spaced frames are resampled: unevenly_spaced_frames_are_resampled_and_said.)
    let e = err(&text(&[frame(0.0), frame(0.0)]), "");
    assert!(e.contains("frame 0 lasts 0 s"), "{e}");
    let e = err("{\"Frames\": [[1, 2, \"x\"]]}", "");
    assert!(e.starts_with("walk.txt: not a DeepMimic motion"), "{e}");
    let e = err(
        &serde_json::json!({"Loop": "bounce", "Frames": [frame(0.1), frame(0.0)]}).to_string(),
        "",
    );
    assert!(e.contains("Loop \"bounce\""), "{e}");
}

#[test]
fn unevenly_spaced_frames_are_resampled_and_said() {
    // Frames 0.1 s then 0.2 s apart; the root moves 1 m then 2 m along x: a uniform speed.
    let at = |dt: f64, x: f64| {
        let mut f = frame(dt);
        f[1] = x;
        f
    };
    let text = serde_json::json!({
        "Loop": "none",
        "Frames": [at(0.1, 0.0), at(0.2, 1.0), at(0.0, 3.0)],
    })
    .to_string();
    let m = parse_deepmimic(&text, "uneven.txt", skeleton("")).unwrap();
    assert_eq!(m.frames.len(), 4, "0.3 s at the shortest spacing");
    assert!((m.frame_time - 0.1).abs() < 1e-12);
    for (k, f) in m.frames.iter().enumerate() {
        let x = f.base.translation.vector.x;
        assert!((x - k as f64).abs() < 1e-9, "frame {k} at x = {x}");
    }
    assert!(
        m.notes[0].contains("resampled to 4 frames"),
        "{:?}",
        m.notes
    );
}
