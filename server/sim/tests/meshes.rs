//! Collision meshes as robot packages ship them: `package://` names resolved against the URDF's
//! folders and a package path, meshes simulated as convex hulls on links without primitives, and
//! the errors a user gets for a mesh that is not there or not a mesh.

use std::path::{Path, PathBuf};

use kinecorr_correspondence::KinematicModel;
use kinecorr_correspondence::synthetic::box_stl;
use kinecorr_sim::meshes::{MeshSearch, resolve};
use kinecorr_sim::{PhysicsConfig, RobotWorld};
use nalgebra::Isometry3;

fn h1() -> (KinematicModel, urdf_rs::Robot) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/robots/h1.urdf");
    (
        KinematicModel::from_urdf_file(&path).unwrap(),
        urdf_rs::read_file(&path).unwrap(),
    )
}

/// H1 standing (hip pitch -0.4, knee 0.8, ankle -0.4) with its soles 2 mm above the ground.
fn standing(model: &KinematicModel) -> kinecorr_correspondence::Configuration {
    let mut c = model.zero_configuration();
    for side in ["left", "right"] {
        for (joint, q) in [("hip_pitch", -0.4), ("knee", 0.8), ("ankle", -0.4)] {
            model
                .set_joint(&mut c, &format!("{side}_{joint}_joint"), &[q])
                .unwrap();
        }
    }
    c.base = Isometry3::translation(0.0, 0.0, 0.975);
    c
}

/// H1 as a package would ship it: every box collision an STL mesh under `ROOT/h1_pkg/meshes`
/// named `package://h1_pkg/...`, other shapes dropped; the URDF's place is ROOT/h1_pkg/urdf.
fn h1_with_mesh_boxes(root: &Path) -> (KinematicModel, urdf_rs::Robot, PathBuf) {
    let (model, mut urdf) = h1();
    let meshes = root.join("h1_pkg/meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    std::fs::create_dir_all(root.join("h1_pkg/urdf")).unwrap();
    for link in &mut urdf.links {
        let mut kept = Vec::new();
        for (k, c) in link.collision.iter().enumerate() {
            if let urdf_rs::Geometry::Box { size } = &c.geometry {
                let name = format!("{}_{k}.stl", link.name);
                std::fs::write(meshes.join(&name), box_stl(size.0)).unwrap();
                let mut c = c.clone();
                c.geometry = urdf_rs::Geometry::Mesh {
                    filename: format!("package://h1_pkg/meshes/{name}"),
                    scale: None,
                };
                kept.push(c);
            }
        }
        link.collision = kept;
    }
    (model, urdf, root.join("h1_pkg/urdf/h1.urdf"))
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kinecorr-meshes-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stood(world: &mut RobotWorld) -> f64 {
    for _ in 0..400 {
        world.step();
    }
    world.state().config.base.translation.vector.z
}

#[test]
fn feet_given_as_meshes_stand_on_their_hulls_as_on_the_primitives() {
    let dir = tmp("stand");
    let (model, mut urdf, file) = h1_with_mesh_boxes(&dir);
    let n = resolve(&mut urdf, &MeshSearch::for_file(&file, &[])).unwrap();
    assert!(n >= 2, "the two soles at least: {n}");
    let init = standing(&model);
    let config = PhysicsConfig::stand();
    let mut meshes = RobotWorld::new(&model, &urdf, &config, &init).unwrap();
    let (_, primitives_urdf) = h1();
    let mut primitives = RobotWorld::new(&model, &primitives_urdf, &config, &init).unwrap();
    let (zm, zp) = (stood(&mut meshes), stood(&mut primitives));
    assert!(zp > 0.9, "H1 stands on its primitive soles: {zp}");
    assert!((zm - zp).abs() < 0.003, "on mesh soles {zm} against {zp}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_package_is_found_through_the_package_path_too() {
    let dir = tmp("path");
    let (_, mut urdf, _) = h1_with_mesh_boxes(&dir);
    // The URDF elsewhere: only the package path leads to the meshes.
    let elsewhere = tmp("elsewhere").join("robot.urdf");
    assert!(resolve(&mut urdf.clone(), &MeshSearch::for_file(&elsewhere, &[])).is_err());
    let n = resolve(
        &mut urdf,
        &MeshSearch::for_file(&elsewhere, std::slice::from_ref(&dir)),
    )
    .unwrap();
    assert!(n >= 2);
    let first = urdf
        .links
        .iter()
        .flat_map(|l| &l.collision)
        .find_map(|c| match &c.geometry {
            urdf_rs::Geometry::Mesh { filename, .. } => Some(filename.clone()),
            _ => None,
        })
        .unwrap();
    assert!(
        Path::new(&first).is_absolute() && Path::new(&first).is_file(),
        "{first}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_unresolved_or_broken_mesh_is_an_error_naming_it() {
    let dir = tmp("bad");
    let (model, urdf, file) = h1_with_mesh_boxes(&dir);
    // Missing: the error names the link, the mesh and where it looked.
    let mut missing = urdf.clone();
    let link = missing
        .links
        .iter_mut()
        .find(|l| !l.collision.is_empty())
        .unwrap();
    link.collision[0].geometry = urdf_rs::Geometry::Mesh {
        filename: "package://h1_pkg/meshes/gone.stl".into(),
        scale: None,
    };
    let err = resolve(&mut missing, &MeshSearch::for_file(&file, &[])).unwrap_err();
    assert!(
        err.contains("collision mesh \"package://h1_pkg/meshes/gone.stl\" not found")
            && err.contains(&dir.join("h1_pkg/meshes/gone.stl").display().to_string())
            && err.contains("--package-path"),
        "{err}"
    );
    // Not resolved at all: building the world says what to do.
    let init = standing(&model);
    let err = RobotWorld::new(&model, &urdf, &PhysicsConfig::stand(), &init)
        .err()
        .expect("unresolved")
        .to_string();
    assert!(err.contains("is not resolved to a file"), "{err}");
    // Not a mesh: the file is named.
    let mut broken = urdf.clone();
    resolve(&mut broken, &MeshSearch::for_file(&file, &[])).unwrap();
    let sole = broken
        .links
        .iter()
        .filter(|l| l.name.contains("ankle"))
        .flat_map(|l| &l.collision)
        .find_map(|c| match &c.geometry {
            urdf_rs::Geometry::Mesh { filename, .. } => Some(filename.clone()),
            _ => None,
        })
        .unwrap();
    std::fs::write(&sole, "solid nothing\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nendloop\nendfacet\nendsolid nothing\n").unwrap();
    let err = RobotWorld::new(&model, &broken, &PhysicsConfig::stand(), &init)
        .err()
        .expect("a degenerate mesh")
        .to_string();
    assert!(err.contains(&sole), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_mesh_feet_lowest_point_is_the_corner_its_box_would_put_down() {
    // Contact-aware retargeting takes the gradient of a foot's lowest point as a point fixed on
    // the link: for a mesh it must be the hull's vertex that the box it was made of would put
    // lowest, at any tilt.
    let root = tmp("probe");
    let (_, urdf, file) = h1_with_mesh_boxes(&root);
    let (_, primitives) = h1();
    let mut meshed = urdf.clone();
    resolve(&mut meshed, &MeshSearch::for_file(&file, &[])).unwrap();
    let link = |u: &urdf_rs::Robot| {
        u.links
            .iter()
            .find(|l| l.name == "left_ankle_link")
            .cloned()
            .unwrap()
    };
    let (box_probe, mesh_probe) = (
        kinecorr_sim::GroundProbe::new(&link(&primitives))
            .unwrap()
            .unwrap(),
        kinecorr_sim::GroundProbe::new(&link(&meshed))
            .unwrap()
            .unwrap(),
    );
    let at = Isometry3::new(
        nalgebra::Vector3::new(0.1, 0.2, 0.08),
        nalgebra::Vector3::new(0.05, -0.1, 0.3),
    );
    let (a, b) = (box_probe.lowest(&at), mesh_probe.lowest(&at));
    assert!((a - b).norm() < 1e-4, "box {a:?}, mesh {b:?}");
    assert!(
        (a.z - kinecorr_sim::lowest_point(&link(&primitives), &at)
            .unwrap()
            .unwrap())
        .abs()
            < 1e-6,
        "the same height as the shapes' box"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn links_apart_at_rest_are_watched_and_found_inside_each_other_when_crossed() {
    // The quality report's self-collision count: pairs touching at the rest pose are the design
    // and dropped; two feet inside each other are found.
    let (model, urdf) = h1();
    let rest = standing(&model);
    let mut fk = kinecorr_correspondence::ForwardKinematics::new(&model);
    fk.update(&model, &rest);
    let all = kinecorr_sim::Clearance::new(&model, &urdf, 1, &[]).unwrap();
    let watched = kinecorr_sim::Clearance::new(&model, &urdf, 1, &[])
        .unwrap()
        .without_pairs_touching_at(&fk.link_poses);
    assert!(watched.pair_count() <= all.pair_count() && watched.pair_count() > 0);
    assert!(
        watched.distances(&fk.link_poses).1 > 0.0,
        "nothing touches at rest"
    );
    // The left foot put where the right one is: the two feet inside each other.
    let (l, r) = (
        model.link_index("left_ankle_link").unwrap(),
        model.link_index("right_ankle_link").unwrap(),
    );
    let mut crossed = fk.link_poses.clone();
    crossed[l] = crossed[r];
    assert!(watched.distances(&crossed).1 < -0.01, "the feet overlap");
}
