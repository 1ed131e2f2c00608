"""training/train.py through a real local server: a smoke run that writes a checkpoint and the
exported policy, a resume from it, and the bad inputs that must fail before any long work."""

import subprocess
import sys

from conftest import ROOT

TRAIN = [sys.executable, str(ROOT / "training/train.py")]


def run(*args, timeout=300):
    return subprocess.run([*TRAIN, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def test_a_smoke_run_writes_checkpoints_and_exports_and_resumes(tmp_path, kinecorr_bin):
    out = run("--iterations", "2", "--num-envs", "2", "--log-dir", str(tmp_path))
    assert out.returncode == 0, out.stderr[-3000:]
    assert "evaluation over 100 steps: mean reward" in out.stdout
    for name in ("model_1.pt", "policy.pt", "policy.onnx"):
        assert (tmp_path / name).exists(), name
    resumed = tmp_path / "resumed"
    out = run("--iterations", "1", "--num-envs", "2", "--log-dir", str(resumed), "--resume", str(tmp_path / "model_1.pt"))
    assert out.returncode == 0, out.stderr[-3000:]
    # rsl-rl continues from the checkpoint's iteration (1) instead of starting at 0.
    assert "to iteration 1" in out.stdout, out.stdout
    assert (resumed / "model_1.pt").exists() and not (resumed / "model_0.pt").exists()


def test_bad_inputs_fail_before_training(tmp_path, kinecorr_bin):
    bad = tmp_path / "bad.toml"
    bad.write_text("[runner]\nmax_iteration = 3\n")
    out = run("--config", str(bad))
    assert out.returncode != 0 and "unknown key 'runner.max_iteration'" in out.stderr
    bad.write_text("[policy]\nhidden_dims = \"big\"\n")
    out = run("--config", str(bad))
    assert out.returncode != 0 and "policy.hidden_dims" in out.stderr
    out = run("--resume", str(tmp_path / "none.pt"))
    assert out.returncode != 0 and "no such checkpoint" in out.stderr
    dead = tmp_path / "dead.toml"
    dead.write_text("[env]\nendpoints = [\"tcp/127.0.0.1:1\"]\nnum_envs = 2\n")
    out = run("--config", str(dead), timeout=120)
    assert out.returncode != 0 and "cannot reach the server" in out.stderr
