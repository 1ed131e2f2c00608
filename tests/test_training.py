"""training/ through a real local server: a smoke run that writes checkpoints, exports, the
evaluation and its pictures; a resume; playing a checkpoint (reproducible metrics); the sweep on
two tiny settings; and the bad inputs that must fail before any long work."""

import json
import os
import subprocess
import sys
import time
import tomllib

from conftest import ROOT
from kinecorr_training import evaluate

PY = sys.executable


def run(command, *args, timeout=300):
    """`python -m kinecorr_training.<command>`, as the console scripts run it."""
    return subprocess.run([PY, "-m", f"kinecorr_training.{command}", *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def test_a_smoke_run_writes_checkpoints_exports_and_evaluation_then_resumes_and_plays(tmp_path, kinecorr_bin):
    out = run("train", "--iterations", "2", "--num-envs", "2", "--log-dir", str(tmp_path))
    assert out.returncode == 0, out.stderr[-3000:]
    for name in ("model_1.pt", "policy.pt", "policy.onnx", "train_config.json", "metrics.json", "rollout.gif", "curves.png"):
        assert (tmp_path / name).exists(), name
    assert "evaluation: seconds walked" in out.stdout
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert 0 < m["seconds_walked"] <= m["horizon_s"] == 20.0
    # The pinned evaluation: 16 starts at evenly spaced phases, each walked time reported.
    assert m["falls"] <= m["envs"] == 16 == len(m["seconds_walked_per_start"])
    assert min(m["seconds_walked_per_start"]) == m["seconds_walked_min"] <= m["seconds_walked_median"] <= 20.0
    # Every fall has its cause and its phase of the gait cycle.
    assert sum(m["falls_by_cause"].values()) == m["falls"] == sum(m["fall_phase_histogram"])
    # Every env starts on the reference at a random phase of a forward walk.
    assert m["reference_distance_m"] > 0.1
    assert m["joint_error_cm"] > 5.0 and m["d_c_m"] > 1.0 and 0 < m["reward_per_step"] < 0.3
    # Each iteration's time, part by part: the parts explain all but 5% of its wall time.
    rows = [json.loads(line) for line in (tmp_path / "timing.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [0, 1]
    for r in rows:
        parts = sum(v for k, v in r.items() if k.endswith("_s") and k not in ("wall_s", "other_s"))
        assert abs(parts + r["other_s"] - r["wall_s"]) < 1e-9
        assert 0 <= r["other_s"] < 0.05 * r["wall_s"], r
        assert r["env_step_s"] > 0 and r["update_s"] > 0 and r["inference_s"] > 0, r
    assert "timing: iteration 1:" in out.stdout

    resumed = tmp_path / "resumed"
    out = run("train", "--iterations", "1", "--num-envs", "2", "--log-dir", str(resumed), "--resume", str(tmp_path / "model_1.pt"), "--no-eval")
    assert out.returncode == 0, out.stderr[-3000:]
    # rsl-rl continues from the checkpoint's iteration (1) instead of starting at 0.
    assert "to iteration 1" in out.stdout, out.stdout
    assert (resumed / "model_1.pt").exists() and not (resumed / "model_0.pt").exists()
    assert not (resumed / "metrics.json").exists()

    # Playing is deterministic: the same checkpoint and seed give the same metrics.
    plays = []
    for k in range(2):
        o = tmp_path / f"play{k}"
        out = run("play", str(tmp_path / "model_1.pt"), "--envs", "3", "--seconds", "2", "--out", str(o))
        assert out.returncode == 0, out.stderr[-3000:]
        plays.append(json.loads((o / "metrics.json").read_text()))
        assert (o / "rollout.gif").exists() and (o / "curves.png").exists()
    assert plays[0] == plays[1]
    assert plays[0]["envs"] == 3 and plays[0]["horizon_s"] == 2.0


def test_the_evaluation_starts_at_spread_phases_without_tracking_termination_and_plays_the_reference(tmp_path, kinecorr_bin):
    c = {"env": {"task_overrides": "action_offset = 'reference'\n[termination]\nmax_d_c = 3.0\nmax_tilt = 0.8\n"}, "runner": {}}
    e = evaluate.evaluation_config(c)

    task = tomllib.loads(e["env"]["task_overrides"])
    assert task == {"action_offset": "reference", "reset_phase": "spread", "termination": {"max_tilt": 0.8}}
    assert "max_d_c" in c["env"]["task_overrides"], "the training config is left as it was"

    out = run("play", "--reference", "--envs", "4", "--seconds", "3", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr[-3000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["checkpoint"] == "reference (zero residual)" and len(m["seconds_walked_per_start"]) == 4
    assert m["reference_distance_m"] > 0.1 and (tmp_path / "rollout.gif").exists()
    # Different phases start differently: the four episodes are not copies of one another.
    assert len(set(m["seconds_walked_per_start"])) > 1 or m["falls"] == 0
    assert run("play").returncode != 0


def test_a_checkpoint_of_another_layout_is_refused(tmp_path, kinecorr_bin):
    out = run("train", "--iterations", "1", "--num-envs", "2", "--log-dir", str(tmp_path), "--no-eval")
    assert out.returncode == 0, out.stderr[-3000:]
    other = tmp_path / "other.toml"
    other.write_text("[env]\nnum_envs = 2\ntask_overrides = 'reference_lookahead = [1]'\n")  # 105 observations instead of 141
    out = run("play", str(tmp_path / "model_0.pt"), "--config", str(other), "--envs", "1")
    assert out.returncode != 0 and "does not fit this observation/action layout" in out.stderr, out.stderr[-2000:]
    out = run("play", str(tmp_path / "none.pt"))
    assert out.returncode != 0 and "no such file" in out.stderr


def test_the_sweep_trains_and_evaluates_each_setting_in_its_own_session(tmp_path, kinecorr_bin):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        'train_config = "configs/train.toml"\niterations = 1\neval_envs = 2\neval_seconds = 1.0\n'
        '[[setting]]\nname = "sigma-1"\ntask = { reward = { sigma = 1.0 } }\n'
        '[[setting]]\nname = "alive"\ntask = { reward = { weights = { correspondence = 1.0, alive = 0.5 } } }\n'
    )
    out = run("sweep", "--sweep", str(sweep), "--out", str(tmp_path / "out"), "--num-envs", "2")
    assert out.returncode == 0, out.stderr[-3000:]
    rows = (tmp_path / "out/sweep.csv").read_text().strip().splitlines()
    assert rows[0].startswith("setting,") and [r.split(",")[0] for r in rows[1:]] == ["sigma-1", "alive"]
    for name in ("sigma-1", "alive"):
        m = json.loads((tmp_path / "out" / name / "metrics.json").read_text())
        assert m["envs"] == 2 and 0 < m["seconds_walked"] <= 1.0
    # The alive bonus of 0.5 per step is in the second setting's reward, not in the first's.
    alive = json.loads((tmp_path / "out/alive/metrics.json").read_text())["reward_per_step"]
    sigma = json.loads((tmp_path / "out/sigma-1/metrics.json").read_text())["reward_per_step"]
    assert alive > 0.5 > sigma
    assert "| sigma-1 |" in (tmp_path / "out/sweep.md").read_text()


def test_one_trainer_uses_every_server_announced_at_a_router(tmp_path, kinecorr_bin):
    from kinecorr_client import LocalRouter, LocalServer, discover

    with LocalRouter() as router:
        with (
            LocalServer("--id", "a", "--connect", router.endpoint, cwd=str(ROOT)) as a,
            LocalServer("--id", "b", "--connect", router.endpoint, cwd=str(ROOT)) as b,
        ):
            deadline = time.monotonic() + 10
            while len(discover(router.endpoint)) < 2 and time.monotonic() < deadline:
                time.sleep(0.2)
            cfg = tmp_path / "router.toml"
            cfg.write_text(f'[env]\nnum_envs = 4\nendpoints = ["{router.endpoint}"]\ndiscover = true\n')
            out = run("train", "--config", str(cfg), "--iterations", "1", "--log-dir", str(tmp_path / "run"), "--no-eval")
            assert out.returncode == 0, out.stderr[-3000:]
            assert (tmp_path / "run/model_0.pt").exists()
            for server in (a, b):
                assert "session opened" in server.log_tail(20000) and "envs=2" in server.log_tail(20000), "two envs on each server"
    cfg.write_text("[env]\nnum_envs = 4\ndiscover = true\n")
    out = run("train", "--config", str(cfg), "--iterations", "1", "--log-dir", str(tmp_path / "bad"))
    assert out.returncode != 0 and "env.discover needs exactly one endpoint" in out.stderr


def test_bad_inputs_fail_before_training(tmp_path, kinecorr_bin):
    bad = tmp_path / "bad.toml"
    bad.write_text("[runner]\nmax_iteration = 3\n")
    out = run("train", "--config", str(bad))
    assert out.returncode != 0 and "unknown key 'runner.max_iteration'" in out.stderr
    bad.write_text('[policy]\nhidden_dims = "big"\n')
    out = run("train", "--config", str(bad))
    assert out.returncode != 0 and "policy.hidden_dims" in out.stderr
    bad.write_text("[runner]\nupdate_threads = 0\n")
    out = run("train", "--config", str(bad))
    assert out.returncode != 0 and "runner.update_threads = 0: expected at least 1" in out.stderr
    out = run("train", "--resume", str(tmp_path / "none.pt"))
    assert out.returncode != 0 and "no such checkpoint" in out.stderr
    dead = tmp_path / "dead.toml"
    dead.write_text('[env]\nendpoints = ["tcp/127.0.0.1:1"]\nnum_envs = 2\n')
    out = run("train", "--config", str(dead), timeout=120)
    assert out.returncode != 0 and "cannot reach the server" in out.stderr
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('train_config = "configs/train.toml"\niterations = 1\n[[setting]]\nname = "a"\ntsk = {}\n')
    out = run("sweep", "--sweep", str(sweep), "--out", str(tmp_path / "s"))
    assert out.returncode != 0 and "unknown key 'tsk'" in out.stderr


def test_the_package_installs_with_its_console_scripts_and_needs_a_checkout(tmp_path):
    """`pip install ./training` gives the kinecorr-* commands; installed outside a checkout, the
    package says it needs one (KINECORR_ROOT) instead of failing later on a missing file."""
    target = tmp_path / "site"
    out = subprocess.run(
        [PY, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--target", str(target), str(ROOT / "training")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    scripts = {p.name for p in (target / "bin").iterdir()}
    assert {"kinecorr-train", "kinecorr-play", "kinecorr-sweep", "kinecorr-ship", "kinecorr-curves", "kinecorr-reference-check"} <= scripts
    env = {k: v for k, v in os.environ.items() if k != "KINECORR_ROOT"}
    env["PYTHONPATH"] = f"{target}{os.pathsep}{ROOT / 'client_py'}"
    out = subprocess.run([PY, str(target / "bin/kinecorr-play"), "--help"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode != 0 and "set KINECORR_ROOT" in out.stderr, out.stderr[-2000:]
    env["KINECORR_ROOT"] = str(ROOT)
    out = subprocess.run([PY, str(target / "bin/kinecorr-play"), "--help"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.startswith("usage: kinecorr-play"), out.stderr[-2000:]


def test_play_saves_a_rerun_recording_of_the_rollout(tmp_path, kinecorr_bin):
    """`kinecorr-play --rrd`: env 0's rollout as a Rerun recording: both graphs, X* and the
    reward terms over the steps, read back with rerun's own reader."""
    from rerun.chunk import RrdReader

    rrd = tmp_path / "rollout.rrd"
    out = run("play", "--reference", "--envs", "2", "--seconds", "0.5", "--out", str(tmp_path / "play"), "--rrd", str(rrd))
    assert out.returncode == 0, out.stderr[-3000:]
    assert f"wrote {rrd}" in out.stdout
    rows: dict[str, int] = {}
    for chunk in RrdReader(rrd).stream():
        rows[str(chunk.entity_path)] = rows.get(str(chunk.entity_path), 0) + chunk.num_rows
    for entity in ("/world/robot", "/world/person", "/world/correspondence", "/d_c", "/reward/correspondence", "/reward/total"):
        assert entity in rows, sorted(rows)
    steps = json.loads((tmp_path / "play/metrics.json").read_text())["seconds_walked_per_start"][0] / 0.02
    assert rows["/world/robot"] == round(steps) + 1, (rows, steps)
    assert rows["/reward/total"] == round(steps)


def test_training_streams_a_live_view_of_env_0(tmp_path, kinecorr_bin):
    """`kinecorr-train --rrd` (or `--rerun URL` for a running viewer): env 0 every
    `--rerun-every` env steps while PPO collects its rollouts."""
    from rerun.chunk import RrdReader

    rrd = tmp_path / "live.rrd"
    out = run("train", "--iterations", "1", "--num-envs", "2", "--log-dir", str(tmp_path / "run"), "--no-eval", "--rrd", str(rrd), "--rerun-every", "4")
    assert out.returncode == 0, out.stderr[-3000:]
    rows = sum(c.num_rows for c in RrdReader(rrd).stream() if str(c.entity_path) == "/world/robot")
    steps = tomllib.loads((ROOT / "configs/train.toml").read_text())["runner"]["num_steps_per_env"]
    assert rows == steps // 4, (rows, steps)


def test_the_progress_curve_counts_training_time_not_the_pause_before_a_resume():
    """A resumed run's logs beside its first run's: the wall clock between the two runs is a pause,
    not training (the shipped walk was trained 1,900 iterations, then resumed for 700)."""
    from kinecorr_training import curves

    first = [(i, 1000.0 + 0.75 * i) for i in range(100)]
    resumed = [(100 + i, 1000.0 + 0.75 * 99 + 480.0 + 0.75 * i) for i in range(50)]
    t = curves.training_time(first + resumed)
    assert len(t) == 150 and t[0] == 0.0
    assert abs(t[99] - 0.75 * 99) < 1e-9
    # The 8-minute gap counts as one iteration.
    assert abs(t[100] - 0.75 * 100) < 1e-9 and abs(t[-1] - 0.75 * 149) < 1e-9


def test_a_shipped_config_names_a_fetched_robot_from_home():
    """A third-party URDF in the cache is written from `~` in a shipped train config (the home
    differs between machines), and config paths read it back from `~`."""
    import pathlib

    from kinecorr_training import config, ship

    fetched = pathlib.Path.home() / ".cache/kinecorr/data/robots/g1_29dof.urdf"
    c = {"env": {"robot": str(fetched)}, "runner": {}}
    shipped = ship.portable(c)
    assert shipped["env"]["robot"] == "~/.cache/kinecorr/data/robots/g1_29dof.urdf"
    assert c["env"]["robot"] == str(fetched), "the run's own config is left as it was"
    assert config.path(shipped["env"]["robot"]) == fetched
    assert ship.portable({"env": {"robot": ""}})["env"]["robot"] == ""
    assert ship.portable({"env": {"robot": "/opt/robots/x.urdf"}})["env"]["robot"] == "/opt/robots/x.urdf"
