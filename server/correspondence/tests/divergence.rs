//! d_C and its analytic gradient: zero on identical embodiments, positive when moved, and the
//! gradient agrees with central finite differences (floating base and every joint type).

use kinecorr_correspondence::kinematics::JointKind;
use kinecorr_correspondence::{
    Configuration, CorrespondenceConfig, Embodiment, ForwardKinematics, KinematicModel, Matcher,
    PoseMetric,
};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

fn root() -> std::path::PathBuf {
    std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
        .join("../..")
}

fn embodiment(file: &str) -> Embodiment {
    let model = KinematicModel::from_urdf_file(root().join("configs/robots").join(file)).unwrap();
    Embodiment::new(model, &Default::default()).unwrap()
}

/// A small model with every joint type, for the gradient check.
fn every_joint_type() -> Embodiment {
    let o = |x: f64, y: f64, z: f64, r: f64| {
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, 0.2 * r, -r),
        )
    };
    let axis = |x: f64, y: f64, z: f64| Unit::new_normalize(Vector3::new(x, y, z));
    let model = KinematicModel::builder("mix", "base", 1.0)
        .link("a", 1.0)
        .link("b", 1.0)
        .link("c", 1.0)
        .link("d", 1.0)
        .link("e", 1.0)
        .joint(
            "ball",
            JointKind::Spherical,
            "base",
            "a",
            o(0.1, 0.0, 0.2, 0.3),
            None,
        )
        .joint(
            "hinge",
            JointKind::Revolute {
                axis: axis(0.2, 1.0, 0.1),
            },
            "a",
            "b",
            o(0.0, 0.3, 0.0, -0.2),
            None,
        )
        .joint(
            "slide",
            JointKind::Prismatic {
                axis: axis(1.0, 0.0, 0.5),
            },
            "b",
            "c",
            o(0.2, 0.0, -0.1, 0.1),
            None,
        )
        .joint(
            "spin",
            JointKind::Continuous {
                axis: axis(0.0, 0.0, 1.0),
            },
            "c",
            "d",
            o(0.0, 0.1, 0.1, 0.4),
            None,
        )
        .joint(
            "weld",
            JointKind::Fixed,
            "d",
            "e",
            o(0.15, 0.0, 0.0, 0.0),
            None,
        )
        .build()
        .unwrap();
    Embodiment::new(model, &Default::default()).unwrap()
}

fn check_gradient(
    learner: &Embodiment,
    expert_poses: &[Isometry3<f64>],
    pairs: Vec<(usize, usize)>,
    config: &Configuration,
) {
    let metric = PoseMetric {
        translation_weight: 1.0,
        rotation_weight: 0.3,
        ..Default::default()
    };
    let corr = kinecorr_correspondence::Correspondence {
        pairs,
        n_expert: expert_poses.len(),
        n_learner: learner.topology().len(),
    };
    let model = learner.model();
    let mut fk = ForwardKinematics::new(model);
    let mut grad = vec![0.0; 6 + model.nq()];
    let d0 =
        corr.divergence_and_gradient(&metric, expert_poses, learner, config, &mut fk, &mut grad);
    let eval = |c: &Configuration| {
        let g = learner.graph(c).unwrap();
        corr.divergence(&metric, expert_poses, &g.poses)
    };
    assert!(
        (d0 - eval(config)).abs() < 1e-12,
        "the value agrees with d_C of the graph"
    );
    let h = 1e-6;
    for k in 0..6 + model.nq() {
        let shifted = |s: f64| {
            let mut c = config.clone();
            if k < 3 {
                c.base.translation.vector[k] += s;
            } else if k < 6 {
                let mut w = Vector3::zeros();
                w[k - 3] = s;
                c.base.rotation = UnitQuaternion::from_scaled_axis(w) * c.base.rotation;
            } else {
                c.q[k - 6] += s;
            }
            c
        };
        let fd = (eval(&shifted(h)) - eval(&shifted(-h))) / (2.0 * h);
        assert!(
            (fd - grad[k]).abs() < 1e-5 * (1.0 + fd.abs()),
            "coordinate {k}: analytic {} vs finite difference {fd}",
            grad[k]
        );
    }
}

fn scattered_expert(n: usize) -> Vec<Isometry3<f64>> {
    (0..n)
        .map(|i| {
            let t = i as f64;
            Isometry3::from_parts(
                Translation3::new(0.3 * (t * 1.3).sin(), 0.2 * (t * 0.7).cos(), 0.9 - 0.07 * t),
                UnitQuaternion::from_euler_angles(0.2 * t, -0.1 * t, 0.3),
            )
        })
        .collect()
}

#[test]
fn gradient_matches_finite_differences_for_every_joint_type() {
    let learner = every_joint_type();
    let n = learner.topology().len();
    let expert = scattered_expert(n);
    let mut config = learner.model().zero_configuration();
    config.base = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 0.4),
        UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
    );
    config.q = vec![0.4, -0.3, 0.2, 0.7, 0.05, -1.1];
    check_gradient(&learner, &expert, (0..n).map(|i| (i, i)).collect(), &config);
}

#[test]
fn gradient_matches_finite_differences_on_h1_and_the_human_skeleton() {
    for file in ["h1.urdf", "human24.urdf"] {
        let learner = embodiment(file);
        let n = learner.topology().len();
        let expert = scattered_expert(n + 3);
        let mut config = learner.model().zero_configuration();
        config.base = Isometry3::from_parts(
            Translation3::new(0.0, 0.1, 1.0),
            UnitQuaternion::from_euler_angles(0.05, 0.1, 0.7),
        );
        for (k, q) in config.q.iter_mut().enumerate() {
            *q = 0.3 * ((k as f64) * 1.7).sin();
        }
        // Expert larger than learner: every learner node is matched, in a scrambled order.
        let pairs: Vec<(usize, usize)> = (0..n).map(|a| ((a * 7 + 2) % (n + 3), a)).collect();
        let mut sorted = pairs.clone();
        sorted.sort();
        check_gradient(&learner, &expert, sorted, &config);
    }
}

#[test]
fn divergence_is_zero_for_the_same_embodiment_and_grows_when_the_learner_moves() {
    let h1 = embodiment("h1.urdf");
    let rest = h1.model().zero_configuration();
    let g = h1.graph(&rest).unwrap();
    let mut matcher = Matcher::new(CorrespondenceConfig::default());
    let r = matcher.solve(&g, &g).unwrap();
    assert_eq!(r.d_c, 0.0);
    assert_eq!(r.correspondence.pairs.len(), 20);
    let metric = matcher.config().distance;
    let mut bent = rest.clone();
    h1.model()
        .set_joint(&mut bent, "left_knee_joint", &[0.8])
        .unwrap();
    let moved = h1.graph(&bent).unwrap();
    let d_bent = r.correspondence.divergence(&metric, &g.poses, &moved.poses);
    assert!(
        d_bent > 0.3,
        "bending a knee moves the ankle about 0.29 m and turns it 0.8 rad: d_C = {d_bent}"
    );
    let mut nan = rest.clone();
    nan.q[3] = f64::NAN;
    let err = h1.graph(&nan).unwrap_err().to_string();
    assert!(
        err.contains("configuration of h1: coordinate 3 is NaN"),
        "{err}"
    );
    let mut more = bent.clone();
    h1.model()
        .set_joint(&mut more, "left_knee_joint", &[1.6])
        .unwrap();
    let d_more = r
        .correspondence
        .divergence(&metric, &g.poses, &h1.graph(&more).unwrap().poses);
    assert!(d_more > d_bent);
}
