"""The shipped walking policy (models/h1_walk) still fits the task and walks: its checkpoint
loads against the task's observation and action layout as shipped, and with the mean action from
a fixed start (phase 0 of the clip, seed 1000) H1 walks at least 10 s without a fall. A task
change that breaks it fails here, and the model is retrained in the same change. The same for the
policies shipped for robots whose task is derived from their URDF alone (models/g1_walk,
models/t1_walk), on the URDFs scripts/test.sh fetches."""

import json
import os
import pathlib

import pytest
import torch

from conftest import ROOT
from kinecorr_training import config, evaluate

MODEL = ROOT / "models/h1_walk"
ROBOTS = pathlib.Path(os.environ.get("KINECORR_CACHE", pathlib.Path.home() / ".cache/kinecorr")) / "data/robots"


def test_the_shipped_policy_fits_the_task_and_walks_ten_seconds(kinecorr_bin, monkeypatch):
    torch.set_num_threads(1)
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    c = config.config_for(MODEL / "model.pt")  # its train_config.json over the current defaults
    m = evaluate.evaluate(MODEL / "model.pt", c, num_envs=1, seconds=10.0)["metrics"]
    assert m["falls"] == 0 and m["seconds_walked"] >= 10.0, m
    # It walks with the reference, not in place.
    assert m["distance_m"] > 0.8 * m["reference_distance_m"] > 2.0, m
    shipped = json.loads((MODEL / "metrics.json").read_text())
    assert shipped["seconds_walked_median"] >= 10.0 and (MODEL / "policy.onnx").exists() and (MODEL / "policy.onnx.data").stat().st_size > 100_000


@pytest.mark.parametrize("folder, urdf", [("g1_walk", "g1_29dof"), ("t1_walk", "t1_29dof")])
def test_a_policy_shipped_for_a_derived_robot_fits_its_task_and_walks_ten_seconds(kinecorr_bin, monkeypatch, folder, urdf):
    torch.set_num_threads(1)
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    model = ROOT / "models" / folder
    c = config.config_for(model / "model.pt")
    assert c["env"]["robot"] == f"~/.cache/kinecorr/data/robots/{urdf}.urdf" and not c["env"]["task_config"] and not c["env"]["retarget_config"]
    c["env"]["robot"] = str(ROBOTS / f"{urdf}.urdf")  # where this machine's cache has it
    m = evaluate.evaluate(model / "model.pt", c, num_envs=1, seconds=10.0)["metrics"]
    assert m["falls"] == 0 and m["seconds_walked"] >= 10.0, m
    assert m["distance_m"] > 0.8 * m["reference_distance_m"] > 2.0, m
    assert json.loads((model / "metrics.json").read_text())["seconds_walked_median"] >= 10.0


def test_the_shipped_contract_is_the_tasks_and_fits_the_onnx_policy(kinecorr_bin, tmp_path):
    """models/h1_walk/contract.json is what `kinecorr contract` reads off the task now, for the
    shipped training config: a task change that moves a joint or an observation term fails here."""
    import subprocess

    import gymnasium as gym
    import numpy as np
    import onnx

    import kinecorr_client  # noqa: F401

    shipped = json.loads((MODEL / "contract.json").read_text())
    c = json.loads((MODEL / "train_config.json").read_text())
    out = tmp_path / "contract.json"
    r = subprocess.run(
        [kinecorr_bin, "contract", "--task-overrides", c["env"]["task_overrides"], "--out", str(out)], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr
    now = json.loads(out.read_text())
    assert {k: v for k, v in shipped.items() if k != "onnx"} == now
    assert shipped["format"] == "kinecorr-contract/1"
    # The terms tile the observation; the ONNX input is that wide, its output one per joint.
    terms = now["observation"]["terms"]
    assert [t["start"] for t in terms] == list(np.cumsum([0] + [t["size"] for t in terms[:-1]]))
    assert sum(t["size"] for t in terms) == now["observation"]["size"] == 141
    model = onnx.load(str(MODEL / "policy.onnx"), load_external_data=False)
    assert [d.dim_value for d in model.graph.input[0].type.tensor_type.shape.dim][-1] == now["observation"]["size"]
    assert [d.dim_value for d in model.graph.output[0].type.tensor_type.shape.dim][-1] == len(now["joints"]) == now["action"]["size"]
    assert shipped["onnx"]["input"] == model.graph.input[0].name
    # The client's termination names are the task's, code by code.
    from kinecorr_client import protocol

    assert now["termination"]["causes"] == [protocol.TERMINATIONS[k] for k in range(len(protocol.TERMINATIONS))]
    # A session of the same task agrees: sizes, and the observation's joint terms in the
    # contract's joint order (at reset, joint positions are the reference's minus standing).
    env = gym.make("kinecorr/H1Imitation-v0", task_overrides=c["env"]["task_overrides"])
    obs, _ = env.reset(seed=0)
    assert obs.shape == (now["observation"]["size"],) and env.action_space.shape == (now["action"]["size"],)
    q = {t["name"]: obs[t["start"] : t["start"] + t["size"]] for t in terms}
    assert abs(q["base_height"][0] - 0.98) < 0.1 and abs(np.linalg.norm(q["gravity"]) - 1.0) < 1e-5
    env.close()
