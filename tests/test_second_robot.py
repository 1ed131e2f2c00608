"""A second robot through the whole loop: JVRC-1 (configs/robots/jvrc1.urdf: 32 joints, 2-DoF
ankles, a 3-DoF waist and neck, 7-DoF arms; a kinematic tree unlike H1's) retargeted, served,
trained for two PPO iterations and played, with no line of code naming it: only its URDF and
two config files (docs/task.md, "Another robot")."""

import json
import subprocess
import sys

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import kinecorr_client  # noqa: F401 (registers the env ids)
from conftest import ROOT

ROBOT = ROOT / "configs/robots/jvrc1.urdf"
TASK = ROOT / "configs/jvrc1_imitation.toml"
RETARGET = ROOT / "configs/jvrc1_retarget.toml"


def test_retargeting_pairs_jvrc1_limb_to_limb(run, tmp_path):
    r = run("retarget", "--robot", str(ROBOT), "--config", str(RETARGET), "--out", str(tmp_path / "t.json"), "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    pairs = {p["expert"]: p["learner"] for p in report["pairs"]}
    # X* by body plan, no joint names: the waist is the chest's, the neck has a partner on this
    # robot (H1 has none), the wrists meet the forearm's end. Within a cluster of co-located
    # joints (JVRC-1's hips, ankles, shoulders, neck and wrist are three or two axes at one
    # point) the most distal one carries the person's joint.
    assert pairs == {
        "base": "PELVIS_S",
        "chest": "WAIST_R",
        "neck": "NECK_P",
        **{f"{s}_hip": f"{S}_HIP_Y" for s, S in (("left", "L"), ("right", "R"))},
        **{f"{s}_knee": f"{S}_KNEE" for s, S in (("left", "L"), ("right", "R"))},
        **{f"{s}_ankle": f"{S}_ANKLE_P" for s, S in (("left", "L"), ("right", "R"))},
        **{f"{s}_shoulder": f"{S}_SHOULDER_Y" for s, S in (("left", "L"), ("right", "R"))},
        **{f"{s}_elbow": f"{S}_ELBOW_P" for s, S in (("left", "L"), ("right", "R"))},
        **{f"{s}_wrist": f"{S}_WRIST_Y" for s, S in (("left", "L"), ("right", "R"))},
    }
    assert report["residual_cm_mean"] < 7.0
    t = json.loads((tmp_path / "t.json").read_text())
    assert len(t["joint_names"]) == 32 and t["robot"] == "jvrc1"
    # Standing where it should: soles on the ground, pelvis about 0.8 m up.
    assert -0.04 < report["foot_height_m"][0] and report["foot_height_m"][1] < 0.02 and report["frames_airborne"] == 0
    assert 0.75 < report["root_height_m"][0] < report["root_height_m"][2] < 0.9


def test_the_generic_env_serves_it_and_passes_the_checker(kinecorr_bin, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the files are named, not found from the working folder
    env = gym.make("kinecorr/Imitation-v0", robot=ROBOT, task_config=TASK, retarget_config=RETARGET, task_overrides='action_offset = "reference"\n')
    assert env.action_space.shape == (32,)
    # 1 + 3 + 6 + 3 x 32 + 2, then 15 matched nodes x 3 x 2 lookahead frames.
    assert env.observation_space.shape == (1 + 3 + 6 + 96 + 2 + 90,)
    check_env(env.unwrapped, skip_render_check=True)
    env.reset(seed=0)
    reward = [env.step(np.zeros(32, np.float32))[1] for _ in range(10)]
    assert all(0.1 < r <= 1.0 for r in reward), reward
    env.close()


def test_a_short_training_and_play_on_the_second_robot(kinecorr_bin, tmp_path):
    cfg = tmp_path / "train.toml"
    cfg.write_text(
        f'[env]\nnum_envs = 4\nrobot = "{ROBOT}"\ntask_config = "{TASK}"\nretarget_config = "{RETARGET}"\ntask_overrides = \'action_offset = "reference"\'\n'
    )

    def module(name, *args):
        """`python -m kinecorr_training.<name>` from a folder outside the checkout."""
        return subprocess.run([sys.executable, "-m", f"kinecorr_training.{name}", *args], cwd=tmp_path, capture_output=True, text=True, timeout=300)

    out = module("train", "--config", str(cfg), "--iterations", "2", "--log-dir", str(tmp_path / "run"), "--no-eval")
    assert out.returncode == 0, out.stderr[-3000:]
    saved = json.loads((tmp_path / "run/train_config.json").read_text())
    assert saved["env"]["robot"] == str(ROBOT)
    play = tmp_path / "play"
    out = module("play", str(tmp_path / "run/model_1.pt"), "--envs", "2", "--seconds", "1", "--out", str(play))
    assert out.returncode == 0, out.stderr[-3000:]
    m = json.loads((play / "metrics.json").read_text())
    assert m["envs"] == 2 and 0 < m["seconds_walked"] <= 1.0 and m["joint_error_cm"] > 0
    assert (play / "rollout.gif").exists()
