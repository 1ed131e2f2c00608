//! An arm whose collision shapes are meshes gets its link spheres too: a mesh is taken as the
//! box around it along its principal axes, so an STL of a box gives the box's own spheres.

use kinecorr_correspondence::KinematicModel;
use kinecorr_correspondence::synthetic::box_stl;
use kinecorr_rmp::geometry::link_spheres;

fn arm(geometry: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.2" rpy="0 0.3 0"/><geometry>{geometry}</geometry></collision></link>
</robot>"#
    )
}

#[test]
fn a_mesh_of_a_box_gives_the_boxs_own_spheres() {
    let dir = std::env::temp_dir().join(format!("kinecorr-rmp-meshes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stl = dir.join("upper.stl");
    std::fs::write(&stl, box_stl([0.08, 0.1, 0.43])).unwrap();
    let spheres = |text: &str| {
        let urdf = urdf_rs::read_from_string(text).unwrap();
        let model = KinematicModel::from_urdf(&urdf, "arm.urdf").unwrap();
        let (s, skipped) = link_spheres(&model, &urdf);
        let mut c: Vec<[f64; 4]> = s
            .iter()
            .map(|s| [s.center.x, s.center.y, s.center.z, s.radius])
            .collect();
        c.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (c, skipped)
    };
    let (boxed, none) = spheres(&arm(r#"<box size="0.08 0.1 0.43"/>"#));
    let (meshed, skipped) = spheres(&arm(&format!(r#"<mesh filename="{}"/>"#, stl.display())));
    assert!(none.is_empty() && skipped.is_empty(), "{skipped:?}");
    assert!(boxed.len() >= 3, "a row along the long side: {boxed:?}");
    assert_eq!(boxed.len(), meshed.len());
    for (a, b) in boxed.iter().zip(&meshed) {
        assert!((0..4).all(|k| (a[k] - b[k]).abs() < 1e-6), "{a:?} vs {b:?}");
    }
    // A mesh name not resolved to a file is skipped and named.
    let (_, skipped) = spheres(&arm(r#"<mesh filename="package://arm/meshes/upper.stl"/>"#));
    assert_eq!(skipped, ["upper"]);
    let _ = std::fs::remove_dir_all(&dir);
}
