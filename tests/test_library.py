"""The motion library end to end: a server serving several clips, a session's `clips` table, the
clip in the client's info and inspection, the evaluation per clip, and `kinecorr retarget` over a
folder of clips (one trajectory each, the summary table and its plausibility figures)."""

import json
import os
import pathlib
import shutil

import numpy as np
import pytest
import torch

from conftest import ROOT
from kinecorr_client import KinecorrError, LocalServer
from kinecorr_client.envs import RemoteVecEnv as H1ImitationVecEnv
from kinecorr_training import config, evaluate

MOTION_DIR = pathlib.Path(os.environ.get("KINECORR_MOTION_DIR", pathlib.Path.home() / ".cache/kinecorr/data/deepmimic"))
TWO = "clips = { humanoid3d_walk = 1.0, humanoid3d_run = 1.0 }\nepisode_length_s = 4.0\n"


@pytest.fixture(scope="module")
def server(kinecorr_bin):
    # The default server: the walk, then every DeepMimic clip beside it.
    with LocalServer(cwd=str(ROOT)) as s:
        yield s


def test_a_session_imitates_the_clips_it_names(server):
    one = H1ImitationVecEnv(num_envs=2, endpoint=server.endpoint)
    assert one.clips == ["humanoid3d_walk"]
    v = H1ImitationVecEnv(num_envs=8, endpoint=server.endpoint, seed=3, task_overrides=TWO)
    assert v.clips == ["humanoid3d_run", "humanoid3d_walk"]
    assert v.single_observation_space.shape[0] == one.single_observation_space.shape[0] + 2
    obs, _ = v.reset(seed=3)
    seen = set()
    for _ in range(30):
        obs, _, terminated, truncated, info = v.step(np.zeros((8, 19), np.float32))
        assert info["clip"].shape == (8,) and set(info["clip"].tolist()) <= {0, 1}
        seen |= set(info["clip"].tolist())
        ins = v.inspect()
        # The one-hot at the end of each observation names the clip the server reports.
        hot = obs[:, -2:]
        assert (hot.sum(axis=1) == 1).all() and (hot.argmax(axis=1) == ins["clip"]).all()
    assert seen == {0, 1}
    with pytest.raises(KinecorrError, match="clips.humanoid3d_moonwalk.*humanoid3d_walk"):
        H1ImitationVecEnv(num_envs=1, endpoint=server.endpoint, task_overrides="clips = { humanoid3d_moonwalk = 1.0 }\n")
    v.close()
    one.close()


def test_the_evaluation_reports_each_clip(server):
    torch.set_num_threads(1)
    c = config.load_config(ROOT / "configs/train.toml")
    c["env"]["task_overrides"] = TWO
    m = evaluate.evaluate(None, c, num_envs=4, seconds=1.0, endpoint=server.endpoint)["metrics"]
    assert set(m["per_clip"]) == {"humanoid3d_run", "humanoid3d_walk"}
    for name, clip in m["per_clip"].items():
        assert clip["envs"] == 2 and 0 < clip["seconds_walked"] <= 1.0 and clip["joint_error_cm"] > 0, (name, clip)
    assert "humanoid3d_run: 2 envs" in evaluate.summary(m)


def test_retarget_over_a_folder_writes_each_clip_and_a_summary(run, tmp_path):
    folder = tmp_path / "clips"
    folder.mkdir()
    for name in ("humanoid3d_run.txt", "humanoid3d_kick.txt", "humanoid3d_roll.txt", "humanoid.urdf"):
        shutil.copy(MOTION_DIR / name, folder / name)
    out = tmp_path / "out"
    r = run("retarget", "--motion", str(MOTION_DIR / "humanoid3d_walk.txt"), "--motion", str(folder), "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    assert [row["clip"] for row in rows] == ["humanoid3d_walk", "humanoid3d_kick", "humanoid3d_roll", "humanoid3d_run"]
    assert [row["calibration"] for row in rows] == ["own", "shared", "shared", "shared"]
    assert json.loads((out / "summary.json").read_text()) == rows
    by = {row["clip"]: row for row in rows}
    assert not by["humanoid3d_kick"]["looping"] and by["humanoid3d_run"]["looping"]
    assert "resampled" in " ".join(by["humanoid3d_roll"]["notes"]), "the roll's uneven frames"
    for row in rows:
        t = json.loads(pathlib.Path(row["out"]).read_text())
        assert len(t["base_position"]) == row["frames"] and row["residual_cm_mean"] < 15.0
        low, high = row["foot_height_m"]
        assert low <= high and row["penetration_cm_max"] >= 0.0 and len(row["root_height_m"]) == 3
    walk = by["humanoid3d_walk"]
    assert walk["foot_height_m"][0] > -0.06 and walk["frames_airborne"] == 0 and walk["root_height_m"][0] > 0.9
    # The roll goes down to the ground; the walk does not.
    assert by["humanoid3d_roll"]["root_height_m"][0] < 0.3 < walk["root_height_m"][0]
    r = run("retarget", "--motion", str(folder), "--out", str(out), "--poses-out", str(tmp_path / "p.json"))
    assert r.returncode == 1 and "--poses-out takes one clip" in r.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    r = run("retarget", "--motion", str(empty), "--out", str(out))
    assert r.returncode == 1 and "no .bvh or DeepMimic .txt clips" in r.stderr


def test_a_server_serves_clips_it_is_given_and_refuses_a_mixed_skeleton(kinecorr_bin, tmp_path, run):
    with LocalServer("--motion", str(MOTION_DIR / "humanoid3d_run.txt"), "--motion", str(MOTION_DIR / "humanoid3d_kick.txt"), cwd=str(tmp_path)) as s:
        v = H1ImitationVecEnv(num_envs=1, endpoint=s.endpoint)
        assert v.clips == ["humanoid3d_run"], "the first clip given is the default"
        v.close()
    bvh = tmp_path / "legs.bvh"
    bvh.write_text((ROOT / "tests/test_cli_motion.py").read_text().split('BVH = """')[1].split('"""')[0])
    r = run("serve", "--motion", str(MOTION_DIR / "humanoid3d_walk.txt"), "--motion", str(bvh), "--listen", "tcp/127.0.0.1:1")
    assert r.returncode == 1 and "legs.bvh" in r.stderr and "same skeleton" in r.stderr, r.stderr
