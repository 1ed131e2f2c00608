"""`kinecorr retarget` and motion inputs of `kinecorr match`, end to end with the real binary."""

import json
import os
import pathlib

import pytest

from conftest import ROOT

MOTION_DIR = pathlib.Path(os.environ.get("KINECORR_MOTION_DIR", pathlib.Path.home() / ".cache/kinecorr/data/deepmimic"))
WALK = MOTION_DIR / "humanoid3d_walk.txt"

BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT LeftUpLeg
  {
    OFFSET 9 -7 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT LeftLeg
    {
      OFFSET 0 -42 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET 0 -41 0
      }
    }
  }
  JOINT RightUpLeg
  {
    OFFSET -9 -7 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT RightLeg
    {
      OFFSET 0 -42 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET 0 -41 0
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.1
0 90 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
0 90 10 0 0 0 0 0 10 0 0 20 0 0 -10 0 0 0
0 90 20 0 0 0 0 0 20 0 0 40 0 0 -20 0 0 0
"""


@pytest.fixture(scope="module")
def walk():
    if not WALK.exists():
        pytest.fail(f"the default walk is missing at {WALK}: scripts/test.sh fetches it (scripts/fetch_motion.py)")
    return WALK


def test_retarget_writes_a_trajectory_with_its_residual(run, walk, tmp_path):
    out = tmp_path / "walk.json"
    r = run("retarget", "--motion", str(walk), "--duration", "3", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["frames"] == 151 and report["rate_hz"] == 50.0
    pairs = {p["expert"]: p["learner"] for p in report["pairs"]}
    assert pairs["base"] == "pelvis" and pairs["left_knee"] == "left_knee_joint"
    t = json.loads(out.read_text())
    assert t["format"] == "kinecorr-trajectory/1"
    assert len(t["joint_names"]) == 19 and len(t["joint_positions"]) == 151
    assert abs(sum(t["residual_cm"]) / 151 - report["residual_cm_mean"]) < 1e-9
    # The robot walks with the person: about 1 m/s for 3 s.
    assert 2.5 < t["base_position"][-1][0] - t["base_position"][0][0] < 3.5


def test_retarget_reports_the_clips_quality_where_the_feet_are_planted(run, walk, tmp_path):
    r = run("retarget", "--motion", str(walk), "--duration", "3", "--out", str(tmp_path / "w.json"), "--json")
    assert r.returncode == 0, r.stderr
    q = json.loads(r.stdout)["quality"]
    # A walk plants each foot about half the time (the person's foot near its lowest and still).
    assert all(40 < n < 110 for n in q["stance_frames"]), q
    assert 0.0 <= q["skate_cm"][0] <= q["skate_cm"][1] and q["stance_float_mm"][0] <= q["stance_float_mm"][1]
    assert q["joint_limit_frames"] == 0 and q["jerk_rms"] > 0
    # The stance foot is held on the ground where the person's is planted (contact-aware
    # retargeting): within the 5 mm threshold, so not flagged.
    assert q["stance_penetration_mm"] <= 5.0 and q["stance_float_mm"][0] <= 10.0, q
    assert q["skate_cm"][0] <= 1.0 and q["skate_cm"][1] <= 3.0 and q["joint_speed_frames"] == 0, q
    assert not any("penetration" in f for f in q["flags"]), q["flags"]
    # Links inside each other (apart at rest) are counted with the deepest overlap, in mm.
    frames, deepest = q["self_collision"]
    assert 0 <= frames <= 151 and (deepest > 1.0) == (frames > 0), q["self_collision"]
    # Played under the task's PD with no policy (16 starts) it still falls within a second
    # (issue 27): flagged with the figure, the threshold and the key that sets it.
    median, shortest = q["survival_s"]
    assert 0.4 < shortest <= median < 1.5, q["survival_s"]
    assert any("(quality.min_survival_s)" in f for f in q["flags"]), q["flags"]
    # The threshold is config: lowered under the figure, the flag comes.
    cfg = tmp_path / "r.toml"
    shipped = (ROOT / "configs/retarget.toml").read_text()
    assert "penetration_mm = 5.0" in shipped and "float_mm = 10.0" in shipped
    cfg.write_text(shipped.replace("penetration_mm = 5.0", f"penetration_mm = {q['stance_penetration_mm'] / 2}"))
    r = run("retarget", "--motion", str(walk), "--duration", "3", "--config", str(cfg), "--out", str(tmp_path / "w.json"), "--json")
    assert r.returncode == 0, r.stderr
    flags = json.loads(r.stdout)["quality"]["flags"]
    assert any(f.startswith("stance foot penetration mm") and "(quality.penetration_mm)" in f for f in flags), flags
    # Without the contact terms (`ground_weight = 0`: the kinematic reference of before
    # 2026-12-24) the stance foot sinks into the ground, flagged.
    assert "ground_weight = 500.0" in shipped
    cfg.write_text(shipped.replace("ground_weight = 500.0", "ground_weight = 0.0"))
    r = run("retarget", "--motion", str(walk), "--duration", "3", "--config", str(cfg), "--out", str(tmp_path / "w.json"), "--json")
    assert r.returncode == 0, r.stderr
    sunk = json.loads(r.stdout)["quality"]
    assert sunk["stance_penetration_mm"] > 20.0, sunk
    assert any("(quality.penetration_mm)" in f for f in sunk["flags"]), sunk["flags"]
    cfg.write_text(shipped.replace("float_mm = 10.0", "float_mm = -1.0"))
    r = run("retarget", "--motion", str(walk), "--config", str(cfg), "--out", str(tmp_path / "w.json"))
    assert r.returncode == 1 and "quality.float_mm" in r.stderr and "expected a finite value > 0" in r.stderr


def test_retarget_without_motion_uses_the_default_walk(run, walk, tmp_path):
    env_out = tmp_path / "d.json"
    r = run("retarget", "--duration", "0.5", "--out", str(env_out))
    assert r.returncode == 0, r.stderr
    assert "base               -> pelvis" in r.stdout


def test_match_reads_a_bvh_motion(run, tmp_path):
    bvh = tmp_path / "legs.bvh"
    bvh.write_text(BVH)
    r = run("match", "--expert", str(bvh), "--bvh-scale", "0.01", "--learner", str(bvh), "--bvh-tpose", "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert all(p["expert"] == p["learner"] for p in report["pairs"])
    assert report["d_c"] == 0.0


def test_match_reads_a_deepmimic_motion_with_its_skeleton(run, walk):
    r = run("match", "--expert", str(walk), "--expert-skeleton", str(MOTION_DIR / "humanoid.urdf"), "--learner", "configs/robots/h1.urdf", "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    # H1's arm ends at the elbow and it has no head: the person's wrists and neck stay unmatched.
    assert len(report["pairs"]) == 12 and set(report["unmatched_expert"]) == {"neck", "left_wrist", "right_wrist"}


def test_bad_motion_inputs(run, tmp_path, walk):
    truncated = tmp_path / "cut.bvh"
    truncated.write_text(BVH.rsplit("\n", 2)[0] + "\n")
    r = run("retarget", "--motion", str(truncated), "--out", str(tmp_path / "x.json"))
    assert r.returncode == 1 and "file ends after 2 of 3 frames" in r.stderr, r.stderr
    r = run("match", "--expert", str(walk), "--expert-skeleton", str(tmp_path / "none.urdf"), "--learner", "configs/robots/h1.urdf")
    assert r.returncode == 1 and "none.urdf" in r.stderr
    r = run("retarget", "--motion", str(truncated.with_name("legs.bvh")), "--out", str(tmp_path / "x.json"))
    assert r.returncode == 1 and "cannot read" in r.stderr
    good = tmp_path / "legs.bvh"
    good.write_text(BVH)
    r = run("retarget", "--motion", str(good), "--bvh-scale", "0", "--out", str(tmp_path / "x.json"))
    assert r.returncode == 1 and "--bvh-scale 0" in r.stderr
    r = run("retarget", "--motion", str(good), "--bvh-scale", "0.01", "--out", str(tmp_path / "x.json"))
    assert r.returncode == 1 and "calibration.human_leg" in r.stderr, r.stderr
    cfg = tmp_path / "r.toml"
    cfg.write_text("[retarget]\nsmoothnes = 1\n")
    r = run("retarget", "--config", str(cfg), "--out", str(tmp_path / "x.json"))
    assert r.returncode == 1 and "unknown field `smoothnes`" in r.stderr, r.stderr
