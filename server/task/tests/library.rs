//! A motion library: several DeepMimic clips in one batch, sharing the walk's calibration; the
//! clip drawn by weight at each reset, the clip in the observation, spread starts per clip, a
//! clip that does not loop ending its episodes, and the errors of a library that cannot work.

use std::path::PathBuf;

use kinecorr_config::TomlConfig;
use kinecorr_correspondence::KinematicModel;
use kinecorr_motion::{Motion, RetargetingConfig, load_deepmimic};
use kinecorr_task::{BatchEnv, Library, ResetPhase, TaskConfig};

fn root() -> PathBuf {
    PathBuf::from(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

fn clip(name: &str) -> (String, Motion) {
    let dir = PathBuf::from(
        std::env::var("KINECORR_MOTION_DIR")
            .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh"),
    );
    let motion = load_deepmimic(
        dir.join(format!("humanoid3d_{name}.txt")),
        dir.join("humanoid.urdf"),
        0.25,
    )
    .expect("the DeepMimic clips (scripts/test.sh fetches them)");
    (name.to_owned(), motion)
}

struct Robot {
    model: KinematicModel,
    urdf: urdf_rs::Robot,
    rc: RetargetingConfig,
}

fn robot() -> Robot {
    let path = root().join("configs/robots/h1.urdf");
    Robot {
        model: KinematicModel::from_urdf_file(&path).unwrap(),
        urdf: urdf_rs::read_file(&path).unwrap(),
        rc: RetargetingConfig::from_file(root().join("configs/retarget.toml")).unwrap(),
    }
}

fn config(clips: &[(&str, f64)]) -> TaskConfig {
    let mut c = TaskConfig::from_file(root().join("configs/h1_imitation.toml")).unwrap();
    c.episode_length_s = 4.0;
    c.clips = clips.iter().map(|(n, w)| (n.to_string(), *w)).collect();
    c
}

fn batch(library: &Library, r: &Robot, cfg: TaskConfig, n: usize) -> BatchEnv {
    let clips = BatchEnv::build_clips(&cfg, library, &r.rc).unwrap();
    BatchEnv::with_clips(cfg, clips, r.model.clone(), r.urdf.clone(), &r.rc, n, 7).unwrap()
}

#[test]
fn resets_draw_clips_by_weight_and_the_observation_says_which() {
    let r = robot();
    let library = Library::new(
        vec![clip("walk"), clip("run"), clip("kick")],
        &r.model,
        &r.rc,
    )
    .unwrap();
    let single = batch(&library, &r, config(&[]), 1);
    let mut b = batch(&library, &r, config(&[("walk", 1.0), ("run", 3.0)]), 200);
    let names: Vec<&str> = b.shared().clips.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["run", "walk"], "the config's clips, by name");
    assert_eq!(
        b.observation_size(),
        single.observation_size() + 2,
        "the clip, one-hot, ends the observation"
    );
    // Every env's one-hot names its clip; the runs are about 3 in 4.
    let obs = b.observations();
    let size = b.observation_size();
    let mut runs = 0;
    for k in 0..200 {
        let clip = b.env(k).unwrap().clip();
        let hot = &obs[k * size + size - 2..(k + 1) * size];
        let mut want = [0.0; 2];
        want[clip] = 1.0;
        assert_eq!(hot, want, "env {k}");
        runs += usize::from(clip == 0);
    }
    assert!((120..=180).contains(&runs), "{runs} of 200 envs run");
    // Each clip's frames come from its own reference: the run's reference is not the walk's.
    let (run, walk) = (
        &b.shared().clips[0].reference,
        &b.shared().clips[1].reference,
    );
    assert_ne!(run.cycle_steps, walk.cycle_steps);
    assert_eq!(
        run.calibration.correspondence().pairs,
        walk.calibration.correspondence().pairs,
        "one X* for the library"
    );
    let out = b.step(&vec![0.0; 200 * b.action_size()]).unwrap();
    for k in 0..200 {
        if !(out.terminated[k] || out.truncated[k]) {
            assert_eq!(usize::from(out.clip[k]), b.env(k).unwrap().clip());
        }
    }
}

#[test]
fn spread_starts_take_the_clips_in_turn_at_even_phases() {
    let r = robot();
    let library = Library::new(vec![clip("walk"), clip("run")], &r.model, &r.rc).unwrap();
    let mut cfg = config(&[("walk", 1.0), ("run", 1.0)]);
    cfg.reset_phase = ResetPhase::Spread;
    let b = batch(&library, &r, cfg, 6);
    let starts: Vec<(usize, usize)> = (0..6)
        .map(|k| (b.env(k).unwrap().clip(), b.env(k).unwrap().frame()))
        .collect();
    let cycles: Vec<usize> = b
        .shared()
        .clips
        .iter()
        .map(|c| c.reference.cycle_steps)
        .collect();
    let expected: Vec<(usize, usize)> = (0..6)
        .map(|k| (k % 2, (k / 2) * cycles[k % 2] / 3))
        .collect();
    assert_eq!(starts, expected);
}

#[test]
fn a_clip_that_does_not_loop_ends_its_episodes_where_it_ends() {
    let r = robot();
    let library = Library::new(vec![clip("walk"), clip("kick")], &r.model, &r.rc).unwrap();
    let mut cfg = config(&[("kick", 1.0)]);
    cfg.termination.min_base_height = -10.0; // only the clip's end may end it
    cfg.termination.max_tilt = 10.0;
    let mut b = batch(&library, &r, cfg, 1);
    let reference = b.shared().clips[0].reference.clone();
    assert!(!reference.looping);
    b.reset(&[0], None, Some((0, 0))).unwrap();
    let actions = vec![0.0; b.action_size()];
    let mut steps = 0;
    loop {
        let out = b.step(&actions).unwrap();
        steps += 1;
        if out.truncated[0] || out.terminated[0] {
            assert!(out.truncated[0], "truncated, not terminated");
            break;
        }
        assert!(steps < 1000);
    }
    assert_eq!(steps, reference.cycle_steps, "the kick's length at 50 Hz");
    assert!(steps < b.shared().config.episode_steps());
}

#[test]
fn a_library_that_cannot_work_says_why() {
    let r = robot();
    let library = Library::new(vec![clip("walk"), clip("run")], &r.model, &r.rc).unwrap();
    let e = library
        .select(&config(&[("moonwalk", 1.0)]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("clips.moonwalk") && e.contains("\"walk\", \"run\""),
        "{e}"
    );
    let e = Library::new(vec![clip("walk"), clip("walk")], &r.model, &r.rc)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("two clips are named \"walk\""), "{e}");
    // A clip of another skeleton (the H1 itself, played as a one-frame motion) is refused.
    let (_, walk) = clip("walk");
    let h1 = Motion {
        name: "h1.urdf".into(),
        skeleton: r.model.clone(),
        frames: vec![r.model.zero_configuration()],
        frame_time: 0.02,
        cycle_offset: None,
        rest: r.model.zero_configuration(),
        notes: vec![],
    };
    let e = Library::new(
        vec![("walk".into(), walk), ("h1".into(), h1)],
        &r.model,
        &r.rc,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("h1.urdf") && e.contains("same skeleton"), "{e}");
    let e = TaskConfig::from_toml_str("clips = { walk = 0.0 }", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("clips.walk") && e.contains("> 0"), "{e}");
}
