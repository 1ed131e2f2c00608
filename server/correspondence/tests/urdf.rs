//! Loading descriptions: the hand-written H1, awkward but valid URDFs, and broken ones.

use kinecorr_correspondence::{
    Embodiment, Error, FixedJointRule, ForwardKinematics, GraphConfig, KinematicModel,
};
use nalgebra::{Point3, Vector3};

fn root() -> std::path::PathBuf {
    std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
        .join("../..")
}

#[test]
fn h1_has_19_actuated_joints_and_its_published_mass() {
    let h1 = KinematicModel::from_urdf_file(root().join("configs/robots/h1.urdf")).unwrap();
    assert_eq!(h1.actuated_joints().count(), 19);
    assert_eq!(h1.nq(), 19);
    assert_eq!(h1.links()[h1.root()].name, "pelvis");
    assert!(
        (h1.total_mass() - 59.338).abs() < 1e-9,
        "mass {}",
        h1.total_mass()
    );
    let g = Embodiment::new(h1, &GraphConfig::default()).unwrap();
    assert_eq!(
        g.topology().len(),
        20,
        "root + 19 joints; the massless IMU frame is folded"
    );
    assert!(!g.topology().names.iter().any(|n| n == "imu_joint"));
}

#[test]
fn h1_standing_pose_puts_the_pelvis_0_97_m_above_the_soles() {
    let path = root().join("configs/robots/h1.urdf");
    let h1 = KinematicModel::from_urdf_file(&path).unwrap();
    let mut stand = h1.zero_configuration();
    for side in ["left", "right"] {
        h1.set_joint(&mut stand, &format!("{side}_hip_pitch_joint"), &[-0.4])
            .unwrap();
        h1.set_joint(&mut stand, &format!("{side}_knee_joint"), &[0.8])
            .unwrap();
        h1.set_joint(&mut stand, &format!("{side}_ankle_joint"), &[-0.4])
            .unwrap();
    }
    let mut fk = ForwardKinematics::new(&h1);
    fk.update(&h1, &stand);
    // The soles: the lowest corners of the foot boxes, read from the URDF's collision geometry.
    let robot = urdf_rs::read_file(&path).unwrap();
    let mut lowest = f64::INFINITY;
    for side in ["left", "right"] {
        let link = robot
            .links
            .iter()
            .find(|l| l.name == format!("{side}_ankle_link"))
            .unwrap();
        let col = &link.collision[0];
        let urdf_rs::Geometry::Box { size } = &col.geometry else {
            panic!("foot is a box")
        };
        let [x, y, z] = col.origin.xyz.0;
        let pose = fk.link_poses[h1.link_index(&link.name).unwrap()];
        for corner in 0..8 {
            let s = |bit: usize, half: f64| if corner & bit == 0 { -half } else { half };
            let p = Point3::from(
                Vector3::new(x, y, z)
                    + Vector3::new(
                        s(1, size.0[0] / 2.0),
                        s(2, size.0[1] / 2.0),
                        s(4, size.0[2] / 2.0),
                    ),
            );
            lowest = lowest.min((pose * p).z);
        }
    }
    let height = -lowest;
    assert!(
        (0.97..=0.98).contains(&height),
        "pelvis {height} m above the soles"
    );
}

const AWKWARD: &str = r#"<?xml version="1.0"?>
<robot name="awkward">
  <link name="base">
    <visual><geometry><mesh filename="package://missing_pkg/meshes/base.stl"/></geometry></visual>
  </link>
  <link name="arm"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><geometry><mesh filename="package://missing_pkg/meshes/arm.dae" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <link name="camera_frame"/>
  <link name="tool"><inertial><mass value="0.5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="camera_joint" type="fixed"><parent link="arm"/><child link="camera_frame"/><origin xyz="0.1 0 0"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0.4 0 0"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="tool"/><child link="tip"/><origin xyz="0.1 0 0"/></joint>
</robot>"#;

#[test]
fn package_meshes_sensor_frames_and_links_without_inertia_load() {
    let model = KinematicModel::from_urdf_str(AWKWARD, "<awkward>").unwrap();
    assert_eq!(model.nq(), 1);
    assert_eq!(model.links()[model.link_index("base").unwrap()].mass, 0.0);
    let names = |rule, include: &[&str], exclude: &[&str]| {
        let cfg = GraphConfig {
            fixed_joints: rule,
            include: include.iter().map(|s| s.to_string()).collect(),
            exclude: exclude.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        };
        Embodiment::new(model.clone(), &cfg)
            .unwrap()
            .topology()
            .names
            .clone()
    };
    assert_eq!(
        names(FixedJointRule::FoldMassless, &[], &[]),
        ["base", "shoulder", "tool_joint", "tip_joint"],
        "the massless camera frame folds, the tool with mass stays, and so does the massless tip \
         that ends it (0.1 m, 17% of the description's size)"
    );
    assert_eq!(
        names(FixedJointRule::FoldAll, &[], &[]),
        ["base", "shoulder"]
    );
    assert_eq!(
        names(FixedJointRule::KeepAll, &[], &[]),
        [
            "base",
            "shoulder",
            "camera_joint",
            "tool_joint",
            "tip_joint"
        ]
    );
    assert_eq!(
        names(FixedJointRule::FoldAll, &["tip_joint"], &[]),
        ["base", "shoulder", "tip_joint"]
    );
    let folded = Embodiment::new(
        model.clone(),
        &GraphConfig {
            fixed_joints: FixedJointRule::FoldAll,
            include: vec!["tip_joint".into()],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(
        folded.topology().edges,
        [[0, 1], [1, 2]],
        "the tip hangs from the shoulder once the tool is folded"
    );
    assert_eq!(
        names(FixedJointRule::FoldMassless, &[], &["shoulder"]),
        ["base", "tool_joint", "tip_joint"]
    );
    let err = Embodiment::new(
        model.clone(),
        &GraphConfig {
            exclude: vec!["elbow".into()],
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("unknown joint \"elbow\""), "{err}");
    let err = Embodiment::new(
        model,
        &GraphConfig {
            include: vec!["shoulder".into()],
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("moving joint"), "{err}");
}

fn error_of(text: &str) -> String {
    let e = KinematicModel::from_urdf_str(text, "<test>").unwrap_err();
    e.to_string()
}

#[test]
fn broken_urdfs_are_errors_that_name_the_problem() {
    assert!(
        error_of("<robot name=\"x\"><link name=\"a\"></robot>")
            .starts_with("malformed URDF <test>")
    );
    assert!(error_of("not xml at all").starts_with("malformed URDF"));
    let e = KinematicModel::from_urdf_str("<robot name=\"empty\"></robot>", "<test>").unwrap_err();
    assert!(matches!(e, Error::EmptyGraph { .. }), "{e}");
    let two_roots = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
    assert!(
        error_of(two_roots).contains("have no parent joint"),
        "{}",
        error_of(two_roots)
    );
    let dangling = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>"#;
    assert!(
        error_of(dangling).contains("joint \"j\" names child link \"ghost\""),
        "{}",
        error_of(dangling)
    );
    let cycle = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(error_of(cycle).contains("cycle"), "{}", error_of(cycle));
    let zero_axis = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint></robot>"#;
    assert!(
        error_of(zero_axis).contains("joint \"j\" has axis"),
        "{}",
        error_of(zero_axis)
    );
    let planar = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="planar"><parent link="a"/><child link="b"/></joint></robot>"#;
    assert!(
        error_of(planar).contains("type Planar"),
        "{}",
        error_of(planar)
    );
    let missing = KinematicModel::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(
        missing
            .to_string()
            .starts_with("cannot read /nonexistent/robot.urdf"),
        "{missing}"
    );
}

#[test]
fn a_massless_placeholder_root_folds_into_its_only_body() {
    let text = r#"<robot name="placeholder">
      <link name="base"/>
      <link name="root"><inertial><mass value="6"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="chest"><inertial><mass value="14"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="root" type="fixed"><parent link="base"/><child link="root"/></joint>
      <joint name="chest" type="spherical"><parent link="root"/><child link="chest"/><origin xyz="0 0.9 0"/></joint>
    </robot>"#;
    let model = KinematicModel::from_urdf_str(text, "<placeholder>").unwrap();
    let g = Embodiment::new(model, &GraphConfig::default()).unwrap();
    assert_eq!(g.topology().names, ["base", "chest"]);
    assert_eq!(g.topology().edges, [[0, 1]]);
}

#[test]
fn the_frames_a_graph_folds_do_not_depend_on_the_order_of_the_files_elements() {
    // ANYmal's shape: a massless root with its body in an inertia frame and an IMU frame, both
    // fixed (the IMU made 3% of the robot here, so the attachment rule keeps it). Folding weighs the body a frame hangs from as folded so far; visited in the
    // file's order, the IMU listed first made the inertia frame a node instead of the IMU.
    let inertial = |m: f64| {
        format!(
            r#"<inertial><mass value="{m}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#
        )
    };
    let elements = [
        r#"<link name="base"/>"#.to_string(),
        format!(r#"<link name="inertia">{}</link>"#, inertial(30.0)),
        format!(r#"<link name="imu">{}</link>"#, inertial(1.0)),
        format!(r#"<link name="leg">{}</link>"#, inertial(2.0)),
        r#"<joint name="to_inertia" type="fixed"><parent link="base"/><child link="inertia"/></joint>"#.to_string(),
        r#"<joint name="to_imu" type="fixed"><parent link="base"/><child link="imu"/><origin xyz="0.04 0.06 0.18"/></joint>"#.to_string(),
        r#"<joint name="hip" type="revolute"><parent link="base"/><child link="leg"/><origin xyz="0.3 0.1 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#.to_string(),
    ];
    let names = |order: &[usize]| {
        let body: String = order.iter().map(|&k| elements[k].as_str()).collect();
        let model =
            KinematicModel::from_urdf_str(&format!(r#"<robot name="r">{body}</robot>"#), "<r>")
                .unwrap();
        let mut n = Embodiment::new(model, &GraphConfig::default())
            .unwrap()
            .topology()
            .names
            .clone();
        n.sort();
        n
    };
    let listed = names(&[0, 1, 2, 3, 4, 5, 6]);
    assert_eq!(listed, ["base", "hip", "to_imu"]);
    assert_eq!(
        names(&[0, 2, 1, 3, 5, 4, 6]),
        listed,
        "the IMU listed first"
    );
    assert_eq!(names(&[6, 3, 5, 2, 4, 1, 0]), listed, "everything reversed");
}

/// One leg on a trunk, with `extra` elements: trunk 10 kg, hip and shank links 1 kg each.
fn leg_with(extra: &str) -> Vec<String> {
    let inertial = |m: f64| {
        format!(
            r#"<inertial><mass value="{m}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#
        )
    };
    let body = format!(
        r#"<robot name="leg"><link name="trunk">{}</link><link name="thigh">{}</link><link name="shank">{}</link>
        <joint name="hip" type="revolute"><parent link="trunk"/><child link="thigh"/><origin xyz="0.2 0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
        <joint name="knee" type="revolute"><parent link="thigh"/><child link="shank"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="0" effort="10" velocity="1"/></joint>
        {extra}</robot>"#,
        inertial(10.0),
        inertial(1.0),
        inertial(1.0)
    );
    let model = KinematicModel::from_urdf_str(&body, "<leg>").unwrap();
    Embodiment::new(model, &GraphConfig::default())
        .unwrap()
        .topology()
        .names
        .clone()
}

#[test]
fn a_light_attachment_beside_a_limb_is_no_node_and_a_limbs_end_is() {
    let link = |name: &str, m: f64| {
        format!(
            r#"<link name="{name}"><inertial><mass value="{m}"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"#
        )
    };
    let fixed = |name: &str, parent: &str, z: f64| {
        format!(
            r#"<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{name}_link"/><origin xyz="0 0.03 {z}"/></joint>"#
        )
    };
    // A motor rotor (0.09 kg, 0.7% of the robot) beside the knee on the thigh, and the same
    // rotor on the trunk beside the hip: attachments. A foot of the same mass ending the shank
    // stays, and so does a 0.5 kg head (4%) beside the hip.
    let names = leg_with(&format!(
        "{}{}{}{}{}{}{}{}",
        link("rotor_link", 0.09),
        fixed("rotor", "thigh", 0.0),
        link("trunk_rotor_link", 0.09),
        fixed("trunk_rotor", "trunk", 0.0),
        link("foot_link", 0.09),
        fixed("foot", "shank", -0.3),
        link("head_link", 0.5),
        fixed("head", "trunk", 0.4),
    ));
    assert_eq!(names, ["trunk", "hip", "knee", "foot", "head"]);
}

#[test]
fn a_massless_frame_ending_a_limb_is_a_node_and_a_contact_point_is_not() {
    // Solo12, HyQ and ANYmal end each lower leg in a massless foot frame: without it the leg
    // would end at the knee. A massless point 2 cm under the shank (2% of the robot's size) is
    // a contact point and folds.
    let tip = |z: f64| {
        format!(
            r#"<link name="tip_link"/><joint name="tip" type="fixed"><parent link="shank"/><child link="tip_link"/><origin xyz="0 0 {z}"/></joint>"#
        )
    };
    assert_eq!(leg_with(&tip(-0.3)), ["trunk", "hip", "knee", "tip"]);
    assert_eq!(leg_with(&tip(-0.02)), ["trunk", "hip", "knee"]);
    // Beside another child of the shank it is a side frame, not the limb's end, and folds.
    let side = format!(
        r#"{}<link name="toe"><inertial><mass value="0.3"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link><joint name="toe_joint" type="revolute"><parent link="shank"/><child link="toe"/><origin xyz="0.1 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        tip(-0.3)
    );
    assert_eq!(leg_with(&side), ["trunk", "hip", "knee", "toe_joint"]);
}

#[test]
fn what_the_graph_does_not_need_never_blocks_and_is_reported() {
    let h1 = std::fs::read_to_string(root().join("configs/robots/h1.urdf")).unwrap();
    // A real-world failure: an empty <texture/> in a material (urdf-rs wants a filename), plus
    // xacro leftovers and Gazebo tags.
    let messy = h1.replacen(
        "<robot name=\"h1\">",
        "<robot name=\"h1\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<material name=\"skin\"><texture /></material>\n<gazebo reference=\"pelvis\"><sensor name=\"imu\"/></gazebo>\n<xacro:property name=\"k\" value=\"1\"/>",
        1,
    );
    assert!(messy.contains("<texture />"), "the fixture was built");
    let (robot, warning) =
        kinecorr_correspondence::kinematics::read_urdf(&messy, "messy.urdf").unwrap();
    let warning = warning.expect("what was ignored is reported");
    assert!(
        warning.contains("messy.urdf")
            && warning.contains("<material>")
            && warning.contains("filename"),
        "{warning}"
    );
    let clean = KinematicModel::from_urdf_str(&h1, "h1.urdf").unwrap();
    let model = KinematicModel::from_urdf(&robot, "messy.urdf").unwrap();
    assert_eq!(model.joints().len(), clean.joints().len());
    assert_eq!(model.nq(), clean.nq());
    // A file that parses as it is carries no warning.
    assert!(
        kinecorr_correspondence::kinematics::read_urdf(&h1, "h1.urdf")
            .unwrap()
            .1
            .is_none()
    );
    // What breaks the kinematics stays an error, even with a texture to strip.
    let broken = messy.replacen("<parent link=\"pelvis\"/>", "<parent link=\"nowhere\"/>", 1);
    assert!(KinematicModel::from_urdf_str(&broken, "broken.urdf").is_err());
}
