//! The imitation task on the default walk: shapes, the paper's reward at the reference, falls,
//! truncation, seeds, isolation of envs, and every bad input.

use kinecorr_config::TomlConfig;
use std::path::PathBuf;

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig, load_deepmimic};
use kinecorr_task::{BatchEnv, EnvParams, TaskConfig, Termination};

fn root() -> PathBuf {
    PathBuf::from(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

fn walk() -> Motion {
    let dir = PathBuf::from(
        std::env::var("KINECORR_MOTION_DIR")
            .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh"),
    );
    load_deepmimic(
        dir.join("humanoid3d_walk.txt"),
        dir.join("humanoid.urdf"),
        0.25,
    )
    .unwrap()
}

fn config() -> TaskConfig {
    let mut c = TaskConfig::from_file(root().join("configs/h1_imitation.toml")).unwrap();
    c.episode_length_s = 2.0; // keeps the reference short for tests
    c
}

fn batch(cfg: TaskConfig, n: usize, seed: u64) -> BatchEnv {
    let path = root().join("configs/robots/h1.urdf");
    let model = KinematicModel::from_urdf_file(&path).unwrap();
    let urdf = urdf_rs::read_file(&path).unwrap();
    let rc = RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap();
    BatchEnv::new(cfg, &walk(), model, urdf, &rc, n, seed).unwrap()
}

/// The action that asks for the reference's joint angles at `frame`.
fn reference_action(b: &BatchEnv, frame: usize) -> Vec<f32> {
    let s = b.shared();
    s.clips[0].reference.robot[frame]
        .q
        .iter()
        .zip(&s.standing)
        .map(|(q, q0)| ((q - q0) / s.config.action_scale) as f32)
        .collect()
}

#[test]
fn shapes_match_the_documented_layout() {
    let b = batch(config(), 3, 1);
    assert_eq!(b.action_size(), 19);
    // height 1, gravity 3, velocities 6, joints 3 x 19, phase 2, 12 matched nodes x 3 x 2 frames.
    assert_eq!(b.observation_size(), 1 + 3 + 6 + 57 + 2 + 72);
    assert_eq!(b.observations().len(), 3 * b.observation_size());
}

#[test]
fn the_reference_action_earns_about_the_references_own_reward_and_a_push_earns_less() {
    let mut cfg = config();
    cfg.reset_joint_noise = 0.0;
    let mut b = batch(cfg, 1, 7);
    let sigma = b.shared().config.reward.sigma;
    let cal = &b.shared().clips[0].reference.calibration;
    let robot_graph = cal
        .robot
        .graph(&b.shared().clips[0].reference.robot[1])
        .unwrap();
    let best = (-cal.correspondence().divergence(
        &cal.config.distance,
        &b.shared().clips[0].reference.expert[1],
        &robot_graph.poses,
    ) / sigma)
        .exp();
    b.reset(&[0], None, Some((0, 0))).unwrap();
    let out = b.step(&reference_action(&b, 1)).unwrap();
    let r = out.terms[0] as f64;
    println!("reference reward {best:.4}, after one step {r:.4}");
    assert!(
        (r - best).abs() < 0.03 * best,
        "correspondence term {r:.4} vs the reference's {best:.4}"
    );
    assert_eq!(
        out.reward,
        vec![out.terms[0]],
        "the default reward is the paper's term alone"
    );
    b.reset(&[0], None, Some((0, 0))).unwrap();
    let mut pushed = reference_action(&b, 1);
    for a in pushed.iter_mut().take(10) {
        *a += 3.0; // legs driven 0.75 rad off the reference
    }
    let mut worse = 0.0;
    for _ in 0..10 {
        worse = b.step(&pushed).unwrap().terms[0] as f64;
    }
    println!("pushed {worse:.4}");
    assert!(
        worse < 0.9 * best,
        "pushed off the reference: {worse:.4} vs {best:.4}"
    );
}

#[test]
fn a_zero_residual_action_tracks_the_reference_and_resets_move_with_it() {
    use kinecorr_task::ActionOffset;
    let mut cfg = config();
    cfg.reset_joint_noise = 0.0;
    let mut standing = batch(cfg.clone(), 1, 7);
    cfg.action_offset = ActionOffset::Reference;
    let mut residual = batch(cfg.clone(), 1, 7);
    standing.reset(&[0], None, Some((0, 0))).unwrap();
    residual.reset(&[0], None, Some((0, 0))).unwrap();
    for k in 1..6 {
        let a = standing.step(&reference_action(&standing, k)).unwrap();
        let b = residual.step(&[0.0; 19]).unwrap();
        // The same targets up to the f32 rounding of the standing-pose action.
        assert!(
            (a.terms[0] - b.terms[0]).abs() < 1e-3,
            "step {k}: {} vs {}",
            a.terms[0],
            b.terms[0]
        );
    }
    // At a reset the base moves with the reference's velocity (forward), or stays at rest.
    let v = residual.shared().clips[0].reference.velocity[10].linear;
    assert!(v.x > 0.3, "the walk goes forward: {v}");
    residual.reset(&[0], None, Some((0, 10))).unwrap();
    let moving = residual.env(0).unwrap().state().base_linear_velocity;
    assert!((moving - v).norm() < 1e-4, "{moving} vs {v}");
    cfg.reset_with_velocity = false;
    let mut still = batch(cfg, 1, 7);
    still.reset(&[0], None, Some((0, 10))).unwrap();
    assert_eq!(
        still.env(0).unwrap().state().base_linear_velocity.norm(),
        0.0
    );
}

#[test]
fn falls_terminate_and_episodes_truncate() {
    // Standing targets with the real gains: passive PD cannot balance H1.
    let mut b = batch(config(), 1, 3);
    let zero = vec![0.0f32; 19];
    let mut fell = None;
    for k in 0..100 {
        let out = b.step(&zero).unwrap();
        if out.terminated[0] {
            fell = Some((k, out));
            break;
        }
        assert!(
            !out.truncated[0] || k + 1 == 100,
            "truncated before the episode length"
        );
    }
    let (_, out) = fell.expect("a passive H1 falls within the 2 s episode");
    assert!(!out.truncated[0]);
    // The final observation holds the fallen state: pelvis below 0.6 m or tilted past 1 rad
    // (gravity's z in the base frame above -cos 1).
    let f = &out.final_observation;
    assert!(
        f[0] < 0.6 || f[3] > -(1.0f32).cos(),
        "final height {} gravity z {}",
        f[0],
        f[3]
    );
    // The cause is the one the final state shows (height is checked first), with its phase.
    let cause = if f[0] < 0.6 {
        Termination::Height
    } else {
        Termination::Tilt
    };
    assert_eq!(out.termination[0], cause as u8);
    assert!((0.0..1.0).contains(&out.phase[0]), "phase {}", out.phase[0]);
    assert!(
        out.observation[0] > 0.8,
        "the returned observation is the new episode's (standing) one"
    );
    // Truncation: a stiff robot that does not fall runs to the episode length.
    let mut cfg = config();
    cfg.physics = kinecorr_sim::PhysicsConfig::stand();
    cfg.episode_length_s = 0.2;
    cfg.termination.max_tilt = 3.0;
    cfg.termination.min_base_height = 0.1;
    let mut b = batch(cfg, 1, 3);
    let flags: Vec<(bool, bool)> = (0..10)
        .map(|_| {
            let o = b.step(&zero).unwrap();
            (o.terminated[0], o.truncated[0])
        })
        .collect();
    assert_eq!(flags[9], (false, true), "{flags:?}");
    assert_eq!(
        b.step(&zero).unwrap().termination[0],
        0,
        "a truncation has no termination cause"
    );
    assert!(flags[..9].iter().all(|f| *f == (false, false)), "{flags:?}");
}

#[test]
fn the_same_seed_gives_the_same_steps_bit_for_bit() {
    let run = || {
        let mut b = batch(config(), 2, 42);
        let mut all = b.observations();
        for k in 0..30 {
            let a: Vec<f32> = (0..38)
                .map(|j| ((k * 38 + j) as f32 * 0.37).sin() * 0.5)
                .collect();
            let o = b.step(&a).unwrap();
            all.extend(o.observation);
            all.extend(o.reward);
        }
        all.iter().map(|v| v.to_bits()).collect::<Vec<u32>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn envs_are_isolated() {
    // Env 0 of a two-env batch sees exactly what a one-env batch with the same seed sees, while
    // env 1 is driven wildly and reset with other parameters.
    let mut alone = batch(config(), 1, 9);
    let mut pair = batch(config(), 2, 9);
    let n = alone.observation_size();
    for k in 0..20 {
        let a: Vec<f32> = (0..19)
            .map(|j| ((k * 19 + j) as f32 * 0.11).cos() * 0.3)
            .collect();
        let wild: Vec<f32> = (0..19)
            .map(|j| if (k + j) % 2 == 0 { 4.0 } else { -4.0 })
            .collect();
        let one = alone.step(&a).unwrap();
        let two = pair.step(&[a.clone(), wild].concat()).unwrap();
        assert_eq!(one.observation[..], two.observation[..n], "step {k}");
        assert_eq!(one.reward[0], two.reward[0]);
        if k == 10 {
            pair.reset(
                &[1],
                Some(&[EnvParams {
                    friction: 0.3,
                    mass_scale: 1.2,
                    gain_scale: 0.5,
                }]),
                None,
            )
            .unwrap();
            assert_eq!(pair.env(1).unwrap().params().friction, 0.3);
        }
    }
}

#[test]
fn bad_inputs_are_clear_errors_and_change_nothing() {
    let mut b = batch(config(), 2, 5);
    let before = b.observations();
    let e = b.step(&[0.0; 37]).unwrap_err().to_string();
    assert_eq!(e, "actions: expected 38 values (2 envs x 19), got 37");
    let mut a = vec![0.0f32; 38];
    a[21] = f32::NAN;
    let e = b.step(&a).unwrap_err().to_string();
    assert_eq!(e, "actions: env 1 joint 2 is NaN; expected a finite number");
    a[21] = f32::INFINITY;
    assert!(b.step(&a).unwrap_err().to_string().contains("is inf"));
    assert_eq!(b.observations(), before, "rejected calls step nothing");
    assert_eq!(
        b.reset(&[2], None, None).unwrap_err().to_string(),
        "env index 2 out of range: the batch has 2 envs"
    );
    assert!(
        b.reset(&[0], None, Some((0, 10_000)))
            .unwrap_err()
            .to_string()
            .contains("expected below")
    );
    let err = |text: &str| {
        TaskConfig::from_toml_str(text, "task.toml")
            .unwrap_err()
            .to_string()
    };
    assert!(err("[reward]\nsigma = -1.0\n").contains("reward.sigma"));
    assert!(err("[reward.weights]\nspeed = 1.0\n").contains("reward.weights.speed: unknown term"));
    assert!(err("episode_lenght_s = 3\n").contains("unknown field `episode_lenght_s`"));
    assert!(err("[physics]\ndt = 0\n").contains("dt"));
}

#[test]
fn a_shoved_robot_earns_less_than_one_left_alone() {
    let mut cfg = config();
    cfg.reset_joint_noise = 0.0;
    let run = |shove: Option<nalgebra::Vector3<f64>>| {
        let mut b = batch(cfg.clone(), 1, 7);
        b.reset(&[0], None, Some((0, 0))).unwrap();
        if let Some(dv) = shove {
            b.push(0, dv).unwrap();
        }
        let mut sum = 0.0;
        for k in 1..=15 {
            sum += b.step(&reference_action(&b, k)).unwrap().terms[0] as f64;
        }
        (
            sum / 15.0,
            b.env(0).unwrap().state().config.base.translation.vector.y,
        )
    };
    let (calm, calm_y) = run(None);
    let (shoved, shoved_y) = run(Some(nalgebra::Vector3::new(0.0, 1.5, 0.0)));
    println!(
        "mean correspondence over 0.3 s: left alone {calm:.4}, shoved sideways at 1.5 m/s {shoved:.4}"
    );
    assert!(
        shoved_y - calm_y > 0.1,
        "the shove moved the base sideways: {shoved_y} vs {calm_y}"
    );
    assert!(shoved < 0.9 * calm, "{shoved} vs {calm}");
    let mut b = batch(cfg.clone(), 1, 7);
    assert!(
        b.push(0, nalgebra::Vector3::new(f64::NAN, 0.0, 0.0))
            .unwrap_err()
            .to_string()
            .contains("push")
    );
    assert!(b.push(3, nalgebra::Vector3::zeros()).is_err());
}

#[test]
fn non_finite_physics_resets_only_that_env() {
    // A shove beyond f32's range makes rapier's state infinite, as a blown-up simulation would.
    let mut b = batch(config(), 2, 5);
    let mut twin = batch(config(), 2, 5);
    b.push(0, nalgebra::Vector3::new(1e39, 0.0, 0.0)).unwrap();
    let zero = vec![0.0f32; 38];
    let out = b.step(&zero).unwrap();
    let reference = twin.step(&zero).unwrap();
    assert!(
        out.termination[0] == Termination::Physics as u8 && out.terminated[0],
        "env 0 flagged and ended"
    );
    assert_eq!(out.termination, vec![Termination::Physics as u8, 0]);
    assert_eq!(out.reward[0], 0.0);
    assert!(
        out.observation.iter().all(|v| v.is_finite()),
        "the new episode's observation is finite"
    );
    assert_eq!(out.termination[1], 0);
    let o = b.observation_size();
    assert_eq!(
        out.observation[o..],
        reference.observation[o..],
        "env 1 is untouched, bit for bit"
    );
    assert_eq!(out.reward[1], reference.reward[1]);
    // The reset env steps on normally.
    let next = b.step(&zero).unwrap();
    assert!(next.termination[0] == 0 && next.observation.iter().all(|v| v.is_finite()));
}

#[test]
fn spread_resets_start_env_k_of_n_at_k_over_n_of_the_cycle_every_time() {
    let mut cfg = config();
    cfg.reset_phase = kinecorr_task::ResetPhase::Spread;
    let n = 4;
    let mut b = batch(cfg, n, 3);
    let cycle = b.shared().clips[0].reference.cycle_steps;
    let expected: Vec<usize> = (0..n).map(|k| k * cycle / n).collect();
    let frames = |b: &BatchEnv| {
        (0..n)
            .map(|k| b.env(k).unwrap().frame())
            .collect::<Vec<_>>()
    };
    assert_eq!(frames(&b), expected);
    let zeros = vec![0.0; n * b.action_size()];
    for _ in 0..3 {
        b.step(&zeros).unwrap();
    }
    assert_ne!(frames(&b), expected);
    b.reset(&(0..n).collect::<Vec<_>>(), None, None).unwrap();
    assert_eq!(frames(&b), expected, "resets return to the same phases");
    // Random phases (the default) differ between envs of different seeds.
    let random = batch(config(), n, 3);
    assert_ne!(frames(&random), expected);
}

#[test]
fn the_task_config_parser_refuses_or_accepts_every_mutation_without_panicking() {
    use rand::SeedableRng;
    let text = std::fs::read_to_string(root().join("configs/h1_imitation.toml")).unwrap();
    let refused = kinecorr_correspondence::synthetic::fuzz_parser(
        "h1_imitation.toml",
        &text,
        &mut rand_pcg::Pcg64::seed_from_u64(40),
        1000,
        |t| TaskConfig::from_toml_str(t, "mutated").map_err(|e| e.to_string()),
        |c| c.validate().expect("an accepted config is valid"),
    );
    assert!(refused > 100, "mutations are refused ({refused} of 1000)");
}

/// The rule for defaults (`kinecorr_config`): a key left out takes the shipped file's value.
#[test]
fn the_default_is_the_shipped_task() {
    let shipped = TaskConfig::from_file(root().join("configs/h1_imitation.toml")).unwrap();
    assert_eq!(shipped, TaskConfig::default());
    // An empty file is the default too, so leaving a key out means "as shipped".
    assert_eq!(TaskConfig::from_toml_str("", "empty").unwrap(), shipped);
}

#[test]
fn every_termination_code_is_its_place_in_the_one_table() {
    for (code, t) in Termination::ALL.iter().enumerate() {
        assert_eq!(*t as usize, code, "{t:?}");
    }
    let names: Vec<&str> = Termination::ALL.iter().map(|t| t.name()).collect();
    assert_eq!(names, ["none", "height", "tilt", "tracking", "physics"]);
}

/// The state env 0 of `b` is in, as another simulator would report it, reached by `action`
/// after `previous`.
fn external(b: &BatchEnv, action: &[f32], previous: &[f32]) -> kinecorr_task::ExternalState {
    let e = b.env(0).unwrap();
    let s = e.state();
    kinecorr_task::ExternalState {
        clip: e.clip(),
        frame: e.frame(),
        config: s.config.clone(),
        base_linear_velocity: s.base_linear_velocity,
        base_angular_velocity: s.base_angular_velocity,
        joint_velocities: s.joint_velocities.clone(),
        action: action.to_vec(),
        previous_action: previous.to_vec(),
    }
}

#[test]
fn a_state_stepped_elsewhere_is_scored_and_observed_as_a_step_is() {
    // Env 0 of `stepped` runs the task; each state it reaches is handed to `scorer`, whose own
    // episode must not move: the observation, the reward terms and the termination are those of
    // the step, bit for bit.
    // As the shipped walk is trained: actions are residuals about the reference.
    let cfg = TaskConfig {
        action_offset: kinecorr_task::ActionOffset::Reference,
        ..config()
    };
    let mut stepped = batch(cfg.clone(), 1, 3);
    let mut scorer = batch(cfg, 1, 3);
    let own = scorer.observations();
    let mut previous = vec![0.0f32; 19];
    for k in 0..15 {
        let mut action = vec![0.0f32; 19];
        action[k % 19] += 0.05;
        let out = stepped.step(&action).unwrap();
        assert!(
            !out.terminated[0] && !out.truncated[0],
            "step {k} ended the episode"
        );
        let s = external(&stepped, &action, &previous);
        let (observation, scored) = scorer.evaluate(&[0], &[s]).unwrap();
        let e = &scored[0];
        assert_eq!(observation, out.observation, "step {k}");
        assert_eq!(e.result.reward as f32, out.reward[0], "step {k}");
        let terms: Vec<f32> = e.result.terms.iter().map(|&t| t as f32).collect();
        assert_eq!(terms, out.terms, "step {k}");
        assert_eq!(e.result.termination as u8, out.termination[0], "step {k}");
        assert_eq!(e.result.phase as f32, out.phase[0], "step {k}");
        // The next step's zero action asks for the reference's angles one frame on.
        let next = stepped.env(0).unwrap().frame() + 1;
        assert_eq!(
            e.offset,
            stepped.shared().clips[0].reference.robot[next].q,
            "step {k}"
        );
        let snap = stepped.snapshots(&[0]).unwrap().remove(0);
        assert_eq!(e.d_c, snap.d_c, "step {k}");
        assert_eq!(e.robot_nodes, snap.robot_nodes, "step {k}");
        assert!(
            e.joint_error > 0.0 && e.joint_error < 0.2,
            "{}",
            e.joint_error
        );
        previous = action;
    }
    assert_eq!(
        scorer.observations(),
        own,
        "the scoring env's episode moved"
    );
    // A state that has fallen is a fall.
    let mut s = external(&stepped, &previous, &previous);
    s.config.base.translation.vector.z = 0.2;
    let (_, fell) = scorer.evaluate(&[0], &[s]).unwrap();
    assert_eq!(fell[0].result.termination, Termination::Height);
}

#[test]
fn a_bad_external_state_is_an_error_naming_its_field() {
    let mut b = batch(config(), 2, 4);
    let zero = vec![0.0f32; 19];
    let good = external(&b, &zero, &zero);
    let message = |b: &mut BatchEnv, i: &[usize], s: Vec<kinecorr_task::ExternalState>| {
        b.evaluate(i, &s).expect_err("refused").to_string()
    };
    let mut short = good.clone();
    short.config.q.pop();
    let m = message(&mut b, &[0], vec![short]);
    assert!(
        m.contains("state joint positions (state 0)") && m.contains("expected 19"),
        "{m}"
    );
    let mut nan = good.clone();
    nan.joint_velocities[4] = f64::NAN;
    let m = message(&mut b, &[0], vec![good.clone(), nan]);
    let m2 = message(
        &mut b,
        &[0, 1],
        vec![good.clone(), {
            let mut s = good.clone();
            s.base_angular_velocity.y = f64::INFINITY;
            s
        }],
    );
    assert!(m.contains("2 states for 1 env indices"), "{m}");
    assert!(
        m2.contains("state base angular velocity (state 1)") && m2.contains("value 1 is inf"),
        "{m2}"
    );
    let mut late = good.clone();
    late.frame = 1_000_000;
    let m = message(&mut b, &[1], vec![late]);
    assert!(
        m.contains("state frame") && m.contains("expected below"),
        "{m}"
    );
    let m = message(&mut b, &[2], vec![good.clone()]);
    assert!(m.contains("env index 2"), "{m}");
    let mut wrong_clip = good;
    wrong_clip.clip = 3;
    let m = message(&mut b, &[0], vec![wrong_clip]);
    assert!(
        m.contains("state clip") && m.contains("expected below 1"),
        "{m}"
    );
}
