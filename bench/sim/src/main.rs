//! Env-steps per second of the batched H1 imitation task (physics, reward and observation
//! included, auto-resets counted) on 1 and 2 threads, plus a breakdown of one step. Prints one
//! JSON object; `run.sh` puts it next to MuJoCo measured in the same run.
//!
//! Usage: bench-sim MOTION_DIR [envs (16)] [seconds per measurement (3)]

use kinecorr_config::TomlConfig;
use std::path::PathBuf;
use std::time::Instant;

use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{RetargetingConfig, load_deepmimic};
use kinecorr_sim::RobotWorld;
use kinecorr_task::{BatchEnv, TaskConfig};

fn actions(n: usize, k: usize) -> Vec<f32> {
    // Small deterministic wiggles: the robot moves and, unbalanced, falls and resets now and then.
    (0..n)
        .map(|j| (((k * n + j) as f32) * 0.618).sin() * 0.3)
        .collect()
}

/// The default walk, H1 and the project's configs.
struct Assets {
    motion: kinecorr_motion::Motion,
    model: KinematicModel,
    urdf: urdf_rs::Robot,
    rc: RetargetingConfig,
    cfg: TaskConfig,
}

fn load(dir: &std::path::Path) -> Assets {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = root.join("configs/robots/h1.urdf");
    Assets {
        motion: load_deepmimic(
            dir.join("humanoid3d_walk.txt"),
            dir.join("humanoid.urdf"),
            0.25,
        )
        .expect("default walk"),
        model: KinematicModel::from_urdf_file(&path).expect("h1"),
        urdf: urdf_rs::read_file(&path).expect("h1"),
        rc: RetargetingConfig::from_file(root.join("configs/retarget.toml"))
            .expect("retarget.toml"),
        // KINECORR_TASK_CONFIG measures another task config (physics variants).
        cfg: TaskConfig::from_file(
            std::env::var_os("KINECORR_TASK_CONFIG")
                .map(PathBuf::from)
                .unwrap_or_else(|| root.join("configs/h1_imitation.toml")),
        )
        .expect("the task config"),
    }
}

/// `bench-sim MOTION_DIR inprocess ENVS STEPS`: median microseconds per batched step of ENVS envs
/// (the in-process side of the transport benchmark). With STEPS 0, blocks on request: each line
/// read from stdin is a step count, answered with a line of that many step times (JSON, us), so
/// that the benchmark can time the in-process step alternating with the remote one.
fn inprocess(dir: &std::path::Path, envs: usize, steps: usize) {
    let a = load(dir);
    let mut b = BatchEnv::new(a.cfg, &a.motion, a.model, a.urdf, &a.rc, envs, 0).expect("batch");
    let zero = vec![0.0f32; b.action_size() * envs];
    for _ in 0..3 {
        b.step(&zero).expect("step");
    }
    let mut block = |n: usize| -> Vec<f64> {
        (0..n)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(b.step(&zero).expect("step"));
                t.elapsed().as_secs_f64() * 1e6
            })
            .collect()
    };
    if steps == 0 {
        for line in std::io::stdin().lines() {
            let n = line
                .expect("stdin")
                .trim()
                .parse()
                .expect("a step count per line");
            println!("{}", serde_json::json!(block(n)));
        }
        return;
    }
    let mut times = block(steps);
    times.sort_by(f64::total_cmp);
    println!(
        "{}",
        serde_json::json!({"envs": envs, "median_step_us": times[times.len() / 2]})
    );
}

/// `bench-sim fidelity MOTION_DIR TASK.toml TRAJECTORY_OUT.json`: retargets 12 s of the default
/// walk to H1 (written to TRAJECTORY_OUT.json, which MuJoCo replays too) and prints the marks
/// `fidelity.py` compares with MuJoCo,
/// as JSON: standing 20 s with the task's gains at the standing pose (pelvis height, drift), and
/// the trajectory's PD targets replayed open loop from its first frame at rest (joint positions
/// and PD torques per control step over the first 0.5 s, and the time to fall, up to 10 s).
/// Joint groups of the step responses (name patterns, as in the task's gains).
const STEP_GROUPS: [&str; 6] = [
    "hip_pitch",
    "knee",
    "ankle",
    "torso",
    "shoulder_pitch",
    "elbow",
];

fn fidelity(dir: &std::path::Path, task: &std::path::Path, trajectory: &std::path::Path) {
    use kinecorr_motion::{Calibration, Retargeter};
    let Assets {
        motion,
        model,
        urdf,
        rc,
        ..
    } = load(dir);
    let cfg = TaskConfig::from_file(task).unwrap_or_else(|e| panic!("{e}"));
    let cal = Calibration::new(&motion, model.clone(), &rc.correspondence, &rc.calibration)
        .expect("calibration");
    let t = Retargeter::new(&cal, rc.retarget.clone())
        .expect("retargeter")
        .run(&motion, 1.0 / cfg.physics.control_dt(), 12.0)
        .expect("retargeting");
    t.save(trajectory).expect("writing the trajectory");
    let names: Vec<String> = model
        .joints()
        .iter()
        .filter(|j| j.kind.dof() == 1)
        .map(|j| j.name.clone())
        .collect();
    assert_eq!(
        names, t.joint_names,
        "the trajectory's joints are H1's, in order"
    );
    let mut stand = model.zero_configuration();
    for (name, v) in [("hip_pitch", -0.4), ("knee", 0.8), ("ankle", -0.4)] {
        for side in ["left", "right"] {
            model
                .set_joint(&mut stand, &format!("{side}_{name}_joint"), &[v])
                .unwrap();
        }
    }
    stand.base = nalgebra::Isometry3::translation(0.0, 0.0, 0.975);
    let mut w = RobotWorld::new(&model, &urdf, &cfg.physics, &stand).expect("world");
    let start = w.state().config.base.translation.vector;
    let mut heights = Vec::new();
    for _ in 0..1000 {
        w.set_targets(&stand.q);
        w.step();
        heights.push(w.state().config.base.translation.vector.z);
    }
    let end = w.state().config.base.translation.vector;
    let first = t.configuration(0);
    let mut w = RobotWorld::new(&model, &urdf, &cfg.physics, &first).expect("world");
    let (mut q, mut tau, mut fall) = (Vec::new(), Vec::new(), None);
    let mut torques = vec![0.0; model.nq()];
    for k in 1..=500 {
        let target = t.configuration(k.min(t.len() - 1)).q;
        w.set_targets(&target);
        let before = w.state();
        w.pd_torques(&target, &before, &mut torques);
        w.step();
        let s = w.state();
        if k <= 25 {
            q.push(s.config.q.clone());
            tau.push(torques.clone());
        }
        if s.config.base.translation.vector.z < 0.6 {
            fall = Some(k as f64 * cfg.physics.control_dt());
            break;
        }
    }
    // Fixed-base step responses: the base welded 2 m up (no ground contact), standing targets,
    // then +0.3 rad on every joint of one group; the group's left joint over 1 s.
    let mut steps = serde_json::Map::new();
    for group in STEP_GROUPS {
        let mut physics = cfg.physics.clone();
        physics.fixed_base = true;
        let mut start = stand.clone();
        start.base = nalgebra::Isometry3::translation(0.0, 0.0, 2.0);
        let mut w = RobotWorld::new(&model, &urdf, &physics, &start).expect("world");
        let mut target = stand.q.clone();
        let joint = model
            .joints()
            .iter()
            .find(|j| j.name.starts_with("left_") && j.name.contains(group))
            .or_else(|| model.joints().iter().find(|j| j.name.contains(group)))
            .expect("a joint of the group");
        for j in model
            .joints()
            .iter()
            .filter(|j| j.name.contains(group) && j.kind.dof() == 1)
        {
            target[j.q_offset] += 0.3;
        }
        let series: Vec<f64> = (0..50)
            .map(|_| {
                w.set_targets(&target);
                w.step();
                w.state().config.q[joint.q_offset]
            })
            .collect();
        steps.insert(group.to_string(), serde_json::json!({"joint": joint.name, "start": stand.q[joint.q_offset], "target": target[joint.q_offset], "q": series}));
    }
    println!(
        "{}",
        serde_json::json!({
            "steps": steps,
            "engine": "rapier", "pd": format!("{:?}", cfg.physics.pd).to_lowercase(), "dt": cfg.physics.dt,
            "substeps": cfg.physics.substeps, "joint_names": names,
            "stand_height": end.z, "stand_min_height": heights.iter().cloned().fold(f64::INFINITY, f64::min),
            "stand_drift": ((end - start).xy()).norm(), "stand_height_1s": heights[49],
            "stand_fall": heights.iter().position(|&h| h < 0.6).map(|k| (k + 1) as f64 * cfg.physics.control_dt()),
            "replay_q": q, "replay_tau": tau,
            "time_to_fall": fall, "replay_seconds": 500.0 * cfg.physics.control_dt(),
        })
    );
}

fn main() {
    let all: Vec<String> = std::env::args().collect();
    if all.get(1).map(String::as_str) == Some("fidelity") {
        let path = |k: usize| std::path::Path::new(&all[k]);
        return fidelity(path(2), path(3), path(4));
    }
    if all.get(2).map(String::as_str) == Some("inprocess") {
        let envs = all.get(3).and_then(|s| s.parse().ok()).expect("envs");
        let steps = all.get(4).and_then(|s| s.parse().ok()).expect("steps");
        return inprocess(std::path::Path::new(&all[1]), envs, steps);
    }
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().expect(
        "usage: bench-sim MOTION_DIR [envs] [seconds] | bench-sim MOTION_DIR inprocess ENVS STEPS",
    ));
    let envs: usize = args.next().map(|s| s.parse().expect("envs")).unwrap_or(16);
    let seconds: f64 = args
        .next()
        .map(|s| s.parse().expect("seconds"))
        .unwrap_or(3.0);
    let Assets {
        motion,
        model,
        urdf,
        rc,
        cfg,
    } = load(&dir);

    let mut report = serde_json::Map::new();
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let (rate, resets) = pool.install(|| {
            let mut b = BatchEnv::new(
                cfg.clone(),
                &motion,
                model.clone(),
                urdf.clone(),
                &rc,
                envs,
                1,
            )
            .expect("batch");
            let a = b.action_size() * envs;
            let (mut steps, mut resets, mut k) = (0usize, 0usize, 0usize);
            let start = Instant::now();
            while start.elapsed().as_secs_f64() < seconds {
                let out = b.step(&actions(a, k)).expect("step");
                resets += out
                    .terminated
                    .iter()
                    .chain(&out.truncated)
                    .filter(|&&d| d)
                    .count();
                steps += envs;
                k += 1;
            }
            (steps as f64 / start.elapsed().as_secs_f64(), resets)
        });
        report.insert(format!("env_steps_per_s_{threads}_threads"), rate.into());
        report.insert(format!("resets_{threads}_threads"), resets.into());
    }

    // Breakdown on one thread, one env: physics alone, the whole step, observations alone.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut b = BatchEnv::new(cfg.clone(), &motion, model.clone(), urdf.clone(), &rc, 1, 1)
            .expect("batch");
        let reps = 2000;
        let start = Instant::now();
        for k in 0..reps {
            b.step(&actions(19, k)).expect("step");
        }
        let step_us = start.elapsed().as_secs_f64() * 1e6 / reps as f64;
        let start = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(b.observations());
        }
        let obs_us = start.elapsed().as_secs_f64() * 1e6 / reps as f64;
        let init = b.shared().clips[0].reference.robot[0].clone();
        let mut w = RobotWorld::new(&model, &urdf, &cfg.physics, &init).expect("world");
        let start = Instant::now();
        for _ in 0..reps {
            w.step();
        }
        let physics_us = start.elapsed().as_secs_f64() * 1e6 / reps as f64;
        let start = Instant::now();
        for _ in 0..50 {
            std::hint::black_box(
                RobotWorld::new(&model, &urdf, &cfg.physics, &init).expect("world"),
            );
        }
        let reset_us = start.elapsed().as_secs_f64() * 1e6 / 50.0;
        report.insert("step_us".into(), step_us.into());
        report.insert("physics_us".into(), physics_us.into());
        report.insert("observation_us".into(), obs_us.into());
        report.insert(
            "reward_and_rest_us".into(),
            (step_us - physics_us - obs_us).into(),
        );
        report.insert("world_rebuild_us".into(), reset_us.into());
    });
    report.insert("envs".into(), envs.into());
    report.insert("dt".into(), cfg.physics.dt.into());
    report.insert("decimation".into(), cfg.physics.decimation.into());
    report.insert("substeps".into(), cfg.physics.substeps.into());
    report.insert(
        "pd".into(),
        format!("{:?}", cfg.physics.pd).to_lowercase().into(),
    );
    println!("{}", serde_json::Value::Object(report));
}
