"""The shipped policy outside rapier: MuJoCo steps H1 under the deployment contract while the real
server observes and scores each MuJoCo state with the task's own code (`Evaluate`). MuJoCo's
state goes to the server and back in the server's terms; a contract that is not the served task's
is refused by name before any step; and the shipped ONNX policy walks in MuJoCo from two of the
pinned evaluation's starts."""

import json

import mujoco
import numpy as np
import pytest
import torch

from conftest import ROOT
from kinecorr_training import config, evaluate, mujoco_engine, runner, ship, sim_to_sim

MODEL = ROOT / "models/h1_walk"


@pytest.fixture
def shipped(kinecorr_bin, monkeypatch):
    torch.set_num_threads(1)
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    return config.config_for(MODEL / "model.pt"), json.loads((MODEL / "contract.json").read_text())


def test_a_mujoco_start_state_is_observed_as_the_server_observes_its_own(shipped):
    c, contract = shipped
    pd, joints = contract["pd"], contract["joints"]
    model = mujoco_engine.build(ROOT / "configs/robots/h1.urdf", pd["kp"], pd["kd"], pd["effort_limit"], joints, ground_contact=["ankle"])
    env = runner.make_env(evaluate.evaluation_config(c), num_envs=2, seed=1000)
    try:
        ins = env.vec.inspect()
        robots = [mujoco_engine.Robot(model, joints) for _ in range(2)]
        for k, r in enumerate(robots):
            r.set_state(ins["base"][k], ins["base_velocity"][k], ins["q"][k], ins["qd"][k])
        states = [r.state() for r in robots]
        # The state comes back in the server's terms: world-frame angular velocity, xyzw quaternion.
        for k, (base, velocity, q, qd) in enumerate(states):
            np.testing.assert_allclose(base, ins["base"][k], atol=1e-6)
            np.testing.assert_allclose(velocity, ins["base_velocity"][k], atol=1e-5)
            np.testing.assert_allclose(q, ins["q"][k], atol=1e-6)
            np.testing.assert_allclose(qd, ins["qd"][k], atol=1e-5)
        zeros = np.zeros((2, len(joints)), np.float32)
        ev = env.vec.evaluate(
            [0, 1],
            clip=ins["clip"],
            frame=ins["frame"],
            base=np.stack([s[0] for s in states]),
            base_velocity=np.stack([s[1] for s in states]),
            q=np.stack([s[2] for s in states]),
            qd=np.stack([s[3] for s in states]),
            action=zeros,
            previous_action=zeros,
        )
        own = env.get_observations()["policy"].numpy()
        np.testing.assert_allclose(ev["observation"], own, atol=2e-4, rtol=1e-4)
        assert (ev["termination"] == 0).all() and (ev["reward"] > 0.4).all(), ev
    finally:
        env.close()
    # One MuJoCo control step under a zero action holds the start pose (the PD works, the floor holds).
    r = robots[0]
    before = r.state()[0][2]
    r.step(r.data.qpos[r.qpos].copy(), substeps=10)
    assert abs(r.state()[0][2] - before) < 0.02


def test_a_contract_that_is_not_the_served_tasks_is_refused_by_name(shipped):
    c, contract = shipped
    served = ship.task_contract(c)
    sim_to_sim.check_contract(contract, served, "the shipped contract")  # the shipped one is the task's
    swapped = {**contract, "joints": [contract["joints"][1], contract["joints"][0], *contract["joints"][2:]]}
    with pytest.raises(SystemExit, match=r"joints: \['left_hip_roll_joint'"):
        sim_to_sim.check_contract(swapped, served, "contract.json")
    slower = {**contract, "control_dt": 0.04, "pd": {**contract["pd"], "kp": [1.0] * 19}}
    with pytest.raises(SystemExit, match=r"control_dt: 0.04.*\n.*pd.kp"):
        sim_to_sim.check_contract(slower, served, "contract.json")
    with pytest.raises(ValueError, match="no joint"):
        mujoco_engine.build(ROOT / "configs/robots/h1.urdf", [1.0], [1.0], [1.0], ["no_such_joint"])


def test_the_shipped_onnx_policy_walks_in_mujoco(shipped):
    # As a deployment runs it: the ONNX export through onnxruntime, by the contract's tensor names.
    c, contract = shipped
    m = sim_to_sim.evaluate_mujoco(MODEL / "model.pt", c, num_envs=2, seconds=3.0, contract=contract, compare_s=1.0, onnx=MODEL / "policy.onnx")["metrics"]
    assert m["policy"] == "the ONNX export, onnxruntime" and m["onnx_vs_checkpoint_max_abs_action"] < 1e-4, m
    assert m["falls"] == 0 and m["seconds_walked_min"] >= 3.0, m
    assert m["distance_m"] > 0.8 * m["reference_distance_m"] > 1.0, m
    assert m["joint_error_cm"] < 20.0, m
    d = m["divergence"]
    assert d["window_s"] == 1.0 and set(d["mean_abs_rad"]) == set(contract["joints"])
    assert mujoco.__version__ in m["engine"]
