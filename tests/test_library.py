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
    # Every clip carries its quality report; one with no planted foot is flagged, not dropped.
    assert all({"skate_cm", "stance_frames", "flags"} <= set(row["quality"]) for row in rows)
    crawl = tmp_path / "crawl"
    crawl.mkdir()
    for name in ("humanoid3d_crawl.txt", "humanoid.urdf"):
        shutil.copy(MOTION_DIR / name, crawl / name)
    r = run("retarget", "--motion", str(MOTION_DIR / "humanoid3d_walk.txt"), "--motion", str(crawl), "--out", str(tmp_path / "c"))
    assert r.returncode == 0, r.stderr
    assert "humanoid3d_crawl flagged: no stance frames" in r.stdout and "its contacts cannot be found" in r.stdout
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


def _person_bvh(step_cm: float, frames: int = 30) -> str:
    """A standing person of our own, 1.68 m in centimetres, Y up, walking along +Z by `step_cm` a
    frame with its knees bending; left is +X (the CMU convention)."""

    def chain(side: str, sign: int) -> str:
        return (
            f"JOINT {side}UpLeg\n{{\nOFFSET {10 * sign} 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            f"JOINT {side}Leg\n{{\nOFFSET 0 -45 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            f"JOINT {side}Foot\n{{\nOFFSET 0 -45 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "End Site\n{\nOFFSET 0 -8 10\n}\n}\n}\n}\n"
        )

    def arm(side: str, sign: int) -> str:
        return (
            f"JOINT {side}Shoulder\n{{\nOFFSET {15 * sign} 15 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            f"JOINT {side}Elbow\n{{\nOFFSET 0 -28 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            f"JOINT {side}Wrist\n{{\nOFFSET 0 -25 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "End Site\n{\nOFFSET 0 -8 0\n}\n}\n}\n}\n"
        )

    hierarchy = (
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        + chain("Left", 1)
        + chain("Right", -1)
        + "JOINT Spine\n{\nOFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        + "JOINT Chest\n{\nOFFSET 0 25 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        + arm("Left", 1)
        + arm("Right", -1)
        + "JOINT Neck\n{\nOFFSET 0 20 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 15 0\n}\n}\n}\n}\n}\n"
    )
    rows = []
    for f in range(frames):
        knee = 20 * abs(np.sin(np.pi * f / 15))
        # Hips, then LeftUpLeg, LeftLeg, LeftFoot, RightUpLeg, RightLeg, RightFoot, Spine, Chest,
        # the two arms' three joints each, Neck: Z X Y rotations in degrees.
        joints = [[0, -knee / 2, 0], [0, knee, 0], [0, -knee / 2, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]] + [[0, 0, 0]] * 9
        rows.append(" ".join(f"{v:g}" for v in [0, 95 - knee / 10, f * step_cm, 0, 0, 0, *sum(joints, [])]))
    return hierarchy + f"MOTION\nFrames: {frames}\nFrame Time: 0.0333333\n" + "\n".join(rows) + "\n"


def test_retarget_over_a_folder_of_bvh_files_detects_their_units(run, tmp_path):
    folder = tmp_path / "bvh"
    folder.mkdir()
    (folder / "stroll.bvh").write_text(_person_bvh(2.0))
    (folder / "walk.bvh").write_text(_person_bvh(4.0))
    out = tmp_path / "out"
    r = run("retarget", "--motion", str(folder), "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    assert "assumed centimetres: the skeleton is 168.000 units tall" in r.stderr and "assumed y up" in r.stderr, r.stderr
    rows = json.loads(r.stdout)
    assert [row["clip"] for row in rows] == ["stroll", "walk"] and [row["calibration"] for row in rows] == ["own", "shared"]
    for row in rows:
        assert (out / f"{row['clip']}.json").exists() and row["residual_cm_mean"] < 25.0, row
        assert any("assumed centimetres" in n for n in row["notes"]) and any("body plan" in n for n in row["notes"]), row["notes"]
        # Scaled to H1 and standing on the ground (within the fit), not 100 times too large.
        assert 0.7 < row["root_height_m"][0] and row["root_height_m"][2] < 1.2, row
