//! The physics time step, by test: the configured rapier step (0.02 s, one per 50 Hz control step,
//! in one solver step with the implicit spring PD and its damping correction) stands 20 s with
//! the stiff set (drift under 3 cm) and tracks the retargeted walk (mean joint error under
//! 0.01 rad over 1 s); rapier's motors need 4 substeps for that (2 drift). How close the
//! configured step stays to MuJoCo is the fidelity benchmark's part (`bench/sim/run.sh`,
//! `docs/benchmarks.md`).

use kinecorr_config::TomlConfig;
use std::path::PathBuf;

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{RetargetingConfig, load_deepmimic};
use kinecorr_sim::{PhysicsConfig, RobotWorld};
use kinecorr_task::TaskConfig;
use kinecorr_task::reference::Reference;

fn root() -> PathBuf {
    PathBuf::from(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

/// (standing drift in m, mean tracking error in rad) at time step `dt` in `substeps` solver
/// substeps (50 Hz control).
fn measure(
    pd: kinecorr_sim::PdModel,
    correction: bool,
    dt: f64,
    substeps: usize,
    model: &KinematicModel,
    urdf: &urdf_rs::Robot,
    reference: &Reference,
) -> (f64, f64) {
    let mut cfg = PhysicsConfig::stand();
    cfg.dt = dt;
    cfg.decimation = (0.02 / dt).round() as usize;
    cfg.substeps = substeps;
    cfg.pd = pd;
    cfg.spring_damping_correction = correction;
    let mut stand = model.zero_configuration();
    for side in ["left", "right"] {
        model
            .set_joint(&mut stand, &format!("{side}_hip_pitch_joint"), &[-0.4])
            .unwrap();
        model
            .set_joint(&mut stand, &format!("{side}_knee_joint"), &[0.8])
            .unwrap();
        model
            .set_joint(&mut stand, &format!("{side}_ankle_joint"), &[-0.4])
            .unwrap();
    }
    stand.base = nalgebra::Isometry3::translation(0.0, 0.0, 0.975);
    let mut w = RobotWorld::new(model, urdf, &cfg, &stand).unwrap();
    w.set_targets(&stand.q);
    w.step();
    let start = w.state().config.base.translation.vector;
    for _ in 0..1000 {
        w.set_targets(&stand.q);
        w.step();
    }
    let end = w.state().config.base.translation.vector;
    let drift = (end - start).norm();
    let mut w = RobotWorld::new(model, urdf, &cfg, &reference.robot[0]).unwrap();
    let (mut err, mut n) = (0.0, 0);
    for k in 1..=50 {
        w.set_targets(&reference.robot[k].q);
        w.step();
        for (a, b) in w.state().config.q.iter().zip(&reference.robot[k].q) {
            err += (a - b).abs();
            n += 1;
        }
    }
    (drift, err / n as f64)
}

#[test]
fn the_configured_step_stands_and_tracks_where_rapier_motors_need_four_substeps() {
    let dir = PathBuf::from(
        std::env::var("KINECORR_MOTION_DIR")
            .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh"),
    );
    let motion = load_deepmimic(
        dir.join("humanoid3d_walk.txt"),
        dir.join("humanoid.urdf"),
        0.25,
    )
    .unwrap();
    let path = root().join("configs/robots/h1.urdf");
    let model = KinematicModel::from_urdf_file(&path).unwrap();
    let urdf = urdf_rs::read_file(&path).unwrap();
    let rc = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    let reference = Reference::build(&motion, model.clone(), &rc, 50.0, 60).unwrap();
    let configured = TaskConfig::from_file(root().join("configs/h1_imitation.toml"))
        .unwrap()
        .physics;
    let passes = |pd, dt: f64, substeps: usize| {
        let correction =
            configured.spring_damping_correction && pd == kinecorr_sim::PdModel::Spring;
        let (drift, tracking) = measure(pd, correction, dt, substeps, &model, &urdf, &reference);
        println!(
            "{pd:?} dt {dt} in {substeps} substeps: standing drift {drift:.3} m, tracking error {tracking:.4} rad"
        );
        drift < 0.03 && tracking < 0.01
    };
    use kinecorr_sim::PdModel::{Motor, Spring};
    let (dt, substeps) = (configured.dt, configured.substeps);
    assert_eq!(configured.pd, Spring);
    assert!(
        passes(Spring, dt, substeps),
        "the configured dt {dt} in {substeps} substeps must pass"
    );
    assert!(passes(Motor, dt, 4), "rapier's motors pass at 4 substeps");
    assert!(
        !passes(Motor, dt, substeps),
        "the motors pass at {substeps} substeps too: the spring buys nothing"
    );
}
