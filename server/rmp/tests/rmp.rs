//! RMPflow and the correspondence follower: the resolve of a hand-computed two-leaf tree, the
//! curvature term, gradients against finite differences, scripted leaders where the limits hold
//! and the obstacle is avoided (while the IK baseline hits it), an unreachable leader, and
//! every bad input.

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::KinematicModel;
use kinecorr_rmp::episode::{Meter, run_follower, run_ik};
use kinecorr_rmp::flow::{Policy, RmpFlow, TaskMap};
use kinecorr_rmp::maps::{ArmKinematics, Coordinate};
use kinecorr_rmp::scripted::{Motion, trajectory};
use kinecorr_rmp::{Follower, TeleopConfig};
use nalgebra::{DMatrix, DVector, Isometry3, Point3};

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
        .join("../..")
}

fn models() -> (KinematicModel, KinematicModel, urdf_rs::Robot) {
    let robots = root().join("configs/robots");
    let leader = KinematicModel::from_urdf_file(robots.join("panda.urdf")).unwrap();
    let follower = KinematicModel::from_urdf_file(robots.join("ur10e.urdf")).unwrap();
    let urdf = urdf_rs::read_file(robots.join("ur10e.urdf")).unwrap();
    (leader, follower, urdf)
}

fn shipped() -> TeleopConfig {
    TeleopConfig::from_file(root().join("configs/teleop.toml")).unwrap()
}

/// A constant RMP.
struct Constant(Vec<f64>, DMatrix<f64>);
impl Policy<()> for Constant {
    fn eval(&mut self, _: &(), _: &[f64], _: &[f64], f: &mut DVector<f64>, m: &mut DMatrix<f64>) {
        f.copy_from_slice(&self.0);
        m.copy_from(&self.1);
    }
}

/// x = q0 + q1.
struct Sum;
impl TaskMap<()> for Sum {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, _: &(), y: &[f64], x: &mut [f64]) {
        x[0] = y[0] + y[1];
    }
    fn jacobian(&mut self, _: &(), y: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        x[0] = y[0] + y[1];
        j[(0, 0)] = 1.0;
        j[(0, 1)] = 1.0;
    }
}

#[test]
fn resolve_of_two_leaves_matches_the_hand_computed_case() {
    // Leaf 1 on x = q0: f = 3, M = 2. Leaf 2 on x = q0 + q1: f = 4, M = 1.
    // M_root = [[3, 1], [1, 1]], f_root = [7, 4], qdd = M^-1 f = [1.5, 2.5]: each leaf gets
    // the acceleration it asks for (3 / 2 on q0, 4 / 1 on q0 + q1).
    let mut flow: RmpFlow<()> = RmpFlow::new(2);
    flow.add(
        "a",
        None,
        Box::new(Coordinate {
            index: 0,
            sign: 1.0,
            offset: 0.0,
        }),
        Some(Box::new(Constant(
            vec![3.0],
            DMatrix::from_element(1, 1, 2.0),
        ))),
    );
    flow.add(
        "b",
        None,
        Box::new(Sum),
        Some(Box::new(Constant(
            vec![4.0],
            DMatrix::from_element(1, 1, 1.0),
        ))),
    );
    let qdd = flow.acceleration(&(), &[0.3, -0.2], &[0.1, 0.5]);
    let (f, m) = flow.root();
    assert!((m - DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 1.0, 1.0])).amax() < 1e-12);
    assert!((f - DVector::from_row_slice(&[7.0, 4.0])).amax() < 1e-12);
    assert!(
        (qdd[0] - 1.5).abs() < 1e-8 && (qdd[1] - 2.5).abs() < 1e-8,
        "{qdd}"
    );
}

/// x = q0^2, curvature by the trait's default (second differences).
struct Square;
impl TaskMap<()> for Square {
    fn dim(&self) -> usize {
        1
    }
    fn eval(&mut self, _: &(), y: &[f64], x: &mut [f64]) {
        x[0] = y[0] * y[0];
    }
    fn jacobian(&mut self, _: &(), y: &[f64], x: &mut [f64], j: &mut DMatrix<f64>) {
        x[0] = y[0] * y[0];
        j[(0, 0)] = 2.0 * y[0];
    }
}

#[test]
fn the_curvature_term_makes_a_nonlinear_leaf_get_its_acceleration() {
    // xdd = 2 q qdd + 2 qd^2; asking for xdd = 1 at q = 0.7, qd = 0.3 needs
    // qdd = (1 - 2 * 0.09) / 1.4, which the pullback's -M Jd qd term provides.
    let mut flow: RmpFlow<()> = RmpFlow::new(1);
    flow.add(
        "square",
        None,
        Box::new(Square),
        Some(Box::new(Constant(
            vec![5.0],
            DMatrix::from_element(1, 1, 5.0),
        ))),
    );
    let qdd = flow.acceleration(&(), &[0.7], &[0.3]);
    let expected = (1.0 - 2.0 * 0.09) / 1.4;
    assert!((qdd[0] - expected).abs() < 1e-6, "{} vs {expected}", qdd[0]);
}

#[test]
fn the_correspondence_gradient_and_the_sphere_jacobians_match_finite_differences() {
    let (leader, follower, urdf) = models();
    let cfg = shipped();
    let mut f = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg).unwrap();
    // The leader somewhere off home, the follower elsewhere.
    let traj = trajectory(
        &leader,
        &f.calibration.leader_home,
        "panda_hand",
        Motion::Circle,
        50.0,
    )
    .unwrap();
    f.set_leader(Some(&traj[60])).unwrap();
    let q = vec![0.3, -1.2, 1.1, -1.9, -1.4, 0.4];
    let expert = f.expert_poses().to_vec();
    let mut rmp = kinecorr_rmp::leaves::CorrespondenceRmp::new(
        f.calibration.follower.clone(),
        Isometry3::identity(),
        f.calibration.correspondence().clone(),
        cfg.correspondence.distance,
        cfg.rmp.correspondence,
    );
    let (d, g) = rmp.divergence_and_gradient(&expert, &q);
    let g = g.to_vec();
    assert!(d > 0.1);
    let h = 1e-6;
    for k in 0..q.len() {
        let (mut a, mut b) = (q.clone(), q.clone());
        a[k] += h;
        b[k] -= h;
        let fd = (rmp.divergence_and_gradient(&expert, &a).0
            - rmp.divergence_and_gradient(&expert, &b).0)
            / (2.0 * h);
        assert!(
            (fd - g[k]).abs() < 1e-5 * (1.0 + fd.abs()),
            "joint {k}: {fd} vs {}",
            g[k]
        );
    }
    // Eq. 5 itself: f = -kp g - kv qd, M = (a |g| + eps) I.
    let qd = vec![0.2, -0.1, 0.05, 0.0, 0.3, -0.2];
    let ctx = kinecorr_rmp::leaves::Context {
        expert,
        leader_valid: true,
        ..Default::default()
    };
    let (mut fv, mut m) = (DVector::zeros(6), DMatrix::zeros(6, 6));
    Policy::eval(&mut rmp, &ctx, &q, &qd, &mut fv, &mut m);
    let c = cfg.rmp.correspondence;
    let norm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    for k in 0..6 {
        assert!((fv[k] - (-c.kp * g[k] - c.kv * qd[k])).abs() < 1e-9);
        assert!((m[(k, k)] - (c.metric_scale * norm + c.metric_floor)).abs() < 1e-9);
    }
    // Sphere centres: Jacobian and curvature against finite differences of the positions.
    let mut arm = ArmKinematics::new(follower.clone(), Isometry3::identity());
    let mut states = Vec::new();
    arm.spheres(&q, &qd, &f.spheres, &mut states);
    assert!(f.spheres.len() > 10);
    let centre = |arm: &mut ArmKinematics, q: &[f64], s: usize| {
        let sp = f.spheres[s];
        (arm.update(q)[sp.link] * Point3::from(sp.center)).coords
    };
    for s in (0..f.spheres.len()).step_by(3) {
        for k in 0..6 {
            let (mut a, mut b) = (q.clone(), q.clone());
            a[k] += h;
            b[k] -= h;
            let fd = (centre(&mut arm, &a, s) - centre(&mut arm, &b, s)) / (2.0 * h);
            assert!(
                (fd - states[s].j.column(k)).amax() < 1e-6,
                "sphere {s} joint {k}"
            );
        }
        // Jd qd = d^2/dt^2 p(q + t qd) at t = 0.
        let t = 1e-4;
        let at = |arm: &mut ArmKinematics, t: f64| {
            let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + t * b).collect();
            centre(arm, &qt, s)
        };
        let fd = (at(&mut arm, t) - 2.0 * at(&mut arm, 0.0) + at(&mut arm, -t)) / (t * t);
        assert!((fd - states[s].c).amax() < 1e-4, "sphere {s} curvature");
    }
}

#[test]
fn scripted_leaders_are_followed_within_limits_and_around_the_obstacle_which_ik_hits() {
    let (leader, follower, urdf) = models();
    let cfg = shipped();
    assert_eq!(
        cfg.obstacle.len(),
        1,
        "the shipped config puts an obstacle in the pick-and-place path"
    );
    for motion in [Motion::Reach, Motion::Circle, Motion::PickPlace] {
        let mut f = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg).unwrap();
        let traj = trajectory(
            &leader,
            &f.calibration.leader_home,
            "panda_hand",
            motion,
            cfg.control.rate_hz,
        )
        .unwrap();
        let mut meter = Meter::new(&f, &cfg.obstacle, cfg.rmp.self_collision.skip_neighbours);
        let rmp = run_follower(&mut f, &traj, &mut meter).summary();
        let mut f = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg).unwrap();
        let mut meter = Meter::new(&f, &cfg.obstacle, cfg.rmp.self_collision.skip_neighbours);
        let ik = run_ik(&mut f, &traj, &mut meter).summary();
        let name = motion.name();
        assert!(
            rmp.joint_margin_min > 0.05 && rmp.speed_margin_min > 0.0 && rmp.clamped == 0,
            "{name}: {rmp:?}"
        );
        assert!(rmp.obstacle_distance_min > 0.0, "{name}: {rmp:?}");
        assert!(rmp.self_distance_min > 0.0, "{name}: {rmp:?}");
        // It follows: on every motion the tool ends where the leader's hand ends (home).
        let mut f = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg).unwrap();
        let final_err = *run_follower(&mut f, &traj, &mut meter)
            .tool_error
            .last()
            .unwrap();
        assert!(
            final_err < 0.02,
            "{name}: the follower rejoins the leader ({final_err} m)"
        );
        if motion != Motion::Reach {
            assert!(
                ik.obstacle_distance_min < 0.0,
                "{name}: the IK baseline goes through the obstacle ({ik:?})"
            );
        }
    }
}

#[test]
fn an_unreachable_leader_leaves_a_residual_but_no_limit_is_crossed() {
    let (leader, follower, urdf) = models();
    let mut cfg = shipped();
    cfg.calibration.scale = kinecorr_rmp::calibration::ScaleRule::Fixed;
    cfg.calibration.scale_factor = 5.0;
    let mut f = Follower::new(leader.clone(), follower, &urdf, &cfg).unwrap();
    let traj = trajectory(
        &leader,
        &f.calibration.leader_home,
        "panda_hand",
        Motion::Overreach,
        cfg.control.rate_hz,
    )
    .unwrap();
    let mut meter = Meter::new(&f, &cfg.obstacle, cfg.rmp.self_collision.skip_neighbours);
    let s = run_follower(&mut f, &traj, &mut meter).summary();
    assert!(s.tool_error_max > 0.1, "the leader is out of reach: {s:?}");
    assert!(
        s.joint_margin_min > 0.0 && s.speed_margin_min > 0.0 && s.clamped == 0,
        "{s:?}"
    );
}

#[test]
fn bad_leader_input_is_refused_and_a_stale_leader_brings_the_follower_to_rest() {
    let (leader, follower, urdf) = models();
    let cfg = shipped();
    let mut f = Follower::new(leader.clone(), follower, &urdf, &cfg).unwrap();
    let err = f.set_leader(Some(&[0.0; 7])).unwrap_err().to_string();
    assert!(
        err.contains("7 joint values; expected 9") && err.contains("panda_joint1"),
        "{err}"
    );
    let mut q = f.calibration.leader_home.q.clone();
    q[2] = f64::NAN;
    let err = f.set_leader(Some(&q)).unwrap_err().to_string();
    assert!(err.contains("joint 2 is NaN"), "{err}");
    // Follow a moving leader for a while, then lose it: no jump, the speed decays to rest.
    let traj = trajectory(
        &leader,
        &f.calibration.leader_home,
        "panda_hand",
        Motion::Circle,
        cfg.control.rate_hz,
    )
    .unwrap();
    for q in &traj[..1500] {
        f.set_leader(Some(q)).unwrap();
        f.step();
    }
    let moving = f.qd.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(moving > 0.05);
    f.set_leader(None).unwrap();
    let before = f.q.clone();
    let mut max_step: f64 = 0.0;
    for _ in 0..2000 {
        let q0 = f.q.clone();
        f.step();
        max_step = max_step.max(
            q0.iter()
                .zip(&f.q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max),
        );
    }
    let still = f.qd.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(!f.following());
    assert!(
        still < 0.05 * moving,
        "at rest after 2 s: {still} rad/s (was {moving})"
    );
    assert!(
        max_step <= moving * f.dt() * 1.01,
        "no jump: {max_step} rad per step"
    );
    let drift = before
        .iter()
        .zip(&f.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        drift < 0.15,
        "it brakes and holds near where it was ({drift} rad)"
    );
    // A valid leader again: it follows again.
    f.set_leader(Some(traj.last().unwrap())).unwrap();
    assert!(f.following());
}

#[test]
fn the_shipped_config_is_the_default_plus_its_obstacle() {
    let mut cfg = shipped();
    cfg.obstacle.clear();
    assert_eq!(cfg, TeleopConfig::default());
}

#[test]
fn config_errors_name_the_key() {
    let err = |text: &str| {
        TeleopConfig::from_toml_str(text, "t.toml")
            .unwrap_err()
            .to_string()
    };
    assert!(err("[rmp.correspondence]\nkpp = 1.0\n").contains("unknown field `kpp`"));
    assert!(err("[loop]\nrate_hz = 0.0\n").contains("loop.rate_hz"));
    assert!(
        err("[[obstacle]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = -1.0\n")
            .contains("obstacle[0]")
    );
    assert!(err("[rmp.obstacle]\nfloor = 2.0\n").contains("rmp.obstacle.floor"));
    let (leader, follower, urdf) = models();
    let mut cfg = TeleopConfig::default();
    cfg.calibration.follower_home = vec![0.0; 5];
    let e = Follower::new(leader, follower, &urdf, &cfg)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("calibration.follower_home") && e.contains("5 values") && e.contains("6 joint"),
        "{e}"
    );
}

#[test]
fn the_teleop_config_parser_refuses_or_accepts_every_mutation_without_panicking() {
    use rand::SeedableRng;
    let text = std::fs::read_to_string(root().join("configs/teleop.toml")).unwrap();
    let refused = kinecorr_correspondence::synthetic::fuzz_parser(
        "teleop.toml",
        &text,
        &mut rand_pcg::Pcg64::seed_from_u64(50),
        1000,
        |t| TeleopConfig::from_toml_str(t, "mutated").map_err(|e| e.to_string()),
        |c| c.validate().expect("an accepted config is valid"),
    );
    assert!(refused > 100, "mutations are refused ({refused} of 1000)");
}

#[test]
fn a_follower_with_nothing_to_keep_clear_is_refused_unless_those_rmps_are_off() {
    let (leader, follower, mut urdf) = models();
    for link in &mut urdf.links {
        link.collision.clear();
    }
    let cfg = shipped();
    let e = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg)
        .err()
        .expect("no collision shapes")
        .to_string();
    assert!(
        e.contains("rmp.self_collision.enabled")
            && e.contains("no <collision> shape on any link")
            && e.contains("no [[obstacle]]"),
        "{e}"
    );
    // Off by name, and no obstacle: it runs, without those RMPs.
    let mut off = cfg.clone();
    off.rmp.self_collision.enabled = false;
    off.obstacle.clear();
    let f = Follower::new(leader.clone(), follower.clone(), &urdf, &off).unwrap();
    assert!(
        f.flow()
            .nodes()
            .iter()
            .all(|n| !n.name.starts_with("self_collision") && !n.name.starts_with("obstacle"))
    );
    // With shapes and the switch off, no self-collision RMP is built either.
    let (_, _, full) = models();
    let f = Follower::new(leader, follower, &full, &off).unwrap();
    assert!(
        f.flow()
            .nodes()
            .iter()
            .all(|n| !n.name.starts_with("self_collision"))
    );
}
