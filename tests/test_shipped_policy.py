"""The shipped walking policy (models/h1_walk) still fits the task and walks: its checkpoint
loads against the task's observation and action layout as shipped, and with the mean action from
a fixed start (phase 0 of the clip, seed 1000) H1 walks at least 10 s without a fall. A task
change that breaks it fails here, and the model is retrained in the same change."""

import json

import torch

from conftest import ROOT
from kinecorr_training import config, evaluate

MODEL = ROOT / "models/h1_walk"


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
