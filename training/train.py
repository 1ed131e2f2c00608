"""PPO (rsl-rl's OnPolicyRunner) on the Kinecorr H1 imitation task through the remote env.

Usage: train.py [--config configs/train.toml] [--log-dir DIR] [--resume CHECKPOINT]
                [--iterations N] [--num-envs N] [--no-eval]

Writes TensorBoard logs, the resolved config (`train_config.json`) and checkpoints
(`model_<it>.pt`, observation normalisation included) into the log dir, exports the policy to
TorchScript (`policy.pt`) and ONNX (`policy.onnx`), then evaluates the final checkpoint the way
play.py does (metrics, rollout GIF, training curves PNG) unless --no-eval.
"""

import argparse
import json
import pathlib
import sys
import tomllib

import torch

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "client_py"))

from kinecorr_client import KinecorrTimeout  # noqa: E402

TEMPLATE = tomllib.loads((ROOT / "configs/train.toml").read_text())
TASK_CONFIG = ROOT / "configs/h1_imitation.toml"
DEFAULT_OUT = pathlib.Path.home() / ".cache/kinecorr/out"


def check(cfg: dict, template: dict = TEMPLATE, where: str = "") -> None:
    """Unknown keys and wrong types are errors that name the key."""
    for key, value in cfg.items():
        name = f"{where}{key}"
        if key not in template:
            raise SystemExit(f"train config: unknown key {name!r}; expected one of {sorted(template)}")
        expected = template[key]
        if isinstance(expected, dict):
            if not isinstance(value, dict):
                raise SystemExit(f"train config: {name} must be a table")
            check(value, expected, name + ".")
        elif isinstance(expected, float) and isinstance(value, int) and not isinstance(value, bool):
            continue
        elif type(value) is not type(expected):
            raise SystemExit(f"train config: {name} = {value!r}: expected a {type(expected).__name__}")


def load_config(path) -> dict:
    """The checked config at `path` over configs/train.toml's values."""
    path = pathlib.Path(path)
    if not path.exists():
        raise SystemExit(f"train config {path}: no such file")
    raw = tomllib.loads(path.read_text())
    check(raw)
    out = {k: dict(v) for k, v in TEMPLATE.items()}
    for k, v in raw.items():
        out[k].update(v)
    return out


def runner_config(c: dict) -> dict:
    p, a = c["policy"], c["algorithm"]
    return {
        "num_steps_per_env": c["runner"]["num_steps_per_env"],
        "save_interval": c["runner"]["save_interval"],
        "logger": "tensorboard",
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {"class_name": "PPO", "optimizer": "adam", "use_clipped_value_loss": True, "schedule": "adaptive",
                      "normalize_advantage_per_mini_batch": False, "rnd_cfg": None, "symmetry_cfg": None, **a},
        "actor": {"class_name": "MLPModel", "hidden_dims": p["hidden_dims"], "activation": p["activation"], "obs_normalization": p["obs_normalization"],
                  "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": p["init_std"], "std_type": "scalar"}},
        "critic": {"class_name": "MLPModel", "hidden_dims": p["hidden_dims"], "activation": p["activation"], "obs_normalization": p["obs_normalization"]},
    }


def make_env(c: dict, num_envs: int | None = None, seed: int | None = None, endpoint=None):
    """The rsl-rl env of config `c` (a local server when no endpoint is configured or given)."""
    from kinecorr_client.rsl_rl import RslRlVecEnv

    e = c["env"]
    endpoint = endpoint or e["endpoints"] or None
    servers = None
    if e["discover"]:
        if not isinstance(endpoint, str) and (endpoint is None or len(endpoint) != 1):
            raise SystemExit(f"env.discover needs exactly one endpoint (the router), not {endpoint}")
        endpoint, servers = (endpoint if isinstance(endpoint, str) else endpoint[0]), "discover"
    try:
        return RslRlVecEnv(num_envs or e["num_envs"], endpoint=endpoint, seed=e["seed"] if seed is None else seed, task_overrides=e["task_overrides"],
                           device=c["runner"]["device"], server_args=("--config", str(TASK_CONFIG)), servers=servers)
    except KinecorrTimeout as err:
        raise SystemExit(f"cannot reach the server at {endpoint}: {err}")
    except ValueError as err:
        raise SystemExit(f"env: {err}")


def make_runner(env, c: dict, log_dir=None):
    from rsl_rl.runners import OnPolicyRunner

    return OnPolicyRunner(env, runner_config(c), log_dir=None if log_dir is None else str(log_dir), device=c["runner"]["device"])


def load_checkpoint(runner, path) -> None:
    if not pathlib.Path(path).exists():
        raise SystemExit(f"checkpoint {path}: no such file")
    try:
        runner.load(str(path))
    except (RuntimeError, KeyError) as err:
        raise SystemExit(f"checkpoint {path} does not fit this observation/action layout or network ({err})")


def train(c: dict, log_dir, resume=None, endpoint=None) -> pathlib.Path:
    """Trains `c["runner"]["max_iterations"]` iterations; returns the final checkpoint's path."""
    log_dir = pathlib.Path(log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    (log_dir / "train_config.json").write_text(json.dumps(c, indent=1))
    env = make_env(c, endpoint=endpoint)
    try:
        runner = make_runner(env, c, log_dir)
        if resume:
            load_checkpoint(runner, resume)
        runner.learn(num_learning_iterations=c["runner"]["max_iterations"])
        final = log_dir / f"model_{runner.current_learning_iteration}.pt"
        runner.save(str(final))
        runner.export_policy_to_jit(str(log_dir))
        runner.export_policy_to_onnx(str(log_dir))
        print(f"trained {c['runner']['max_iterations']} iterations (to iteration {runner.current_learning_iteration}); logs and checkpoints in {log_dir}")
        return final
    finally:
        env.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=str(ROOT / "configs/train.toml"))
    ap.add_argument("--log-dir", default=str(DEFAULT_OUT / "train"))
    ap.add_argument("--resume")
    ap.add_argument("--iterations", type=int)
    ap.add_argument("--num-envs", type=int)
    ap.add_argument("--no-eval", action="store_true", help="skip the evaluation of the final checkpoint")
    args = ap.parse_args()
    c = load_config(args.config)
    if args.iterations is not None:
        c["runner"]["max_iterations"] = args.iterations
    if args.num_envs is not None:
        c["env"]["num_envs"] = args.num_envs
    if args.resume and not pathlib.Path(args.resume).exists():
        raise SystemExit(f"--resume {args.resume}: no such checkpoint")
    torch.set_num_threads(1)
    final = train(c, args.log_dir, resume=args.resume)
    if not args.no_eval:
        import play

        play.report(play.evaluate(final, c), pathlib.Path(args.log_dir))


if __name__ == "__main__":
    main()
