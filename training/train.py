"""PPO (rsl-rl's OnPolicyRunner) on the Kinecorr H1 imitation task through the remote env.

Usage: train.py [--config configs/train.toml] [--log-dir DIR] [--resume CHECKPOINT]
                [--iterations N] [--num-envs N]

Writes TensorBoard logs and checkpoints (`model_<it>.pt`, observation normalisation included)
into the log dir, then exports the policy to TorchScript (`policy.pt`) and ONNX (`policy.onnx`)
and prints a short evaluation (mean reward per step, mean episode length).
"""

import argparse
import pathlib
import sys
import tomllib

import torch

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "client_py"))

from kinecorr_client import KinecorrTimeout  # noqa: E402

TEMPLATE = tomllib.loads((ROOT / "configs/train.toml").read_text())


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


def merged(cfg: dict) -> dict:
    out = {k: dict(v) for k, v in TEMPLATE.items()}
    for k, v in cfg.items():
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=str(ROOT / "configs/train.toml"))
    ap.add_argument("--log-dir", default=str(pathlib.Path.home() / ".cache/kinecorr/out/train"))
    ap.add_argument("--resume")
    ap.add_argument("--iterations", type=int)
    ap.add_argument("--num-envs", type=int)
    args = ap.parse_args()
    raw = tomllib.loads(pathlib.Path(args.config).read_text())
    check(raw)
    c = merged(raw)
    if args.iterations is not None:
        c["runner"]["max_iterations"] = args.iterations
    if args.num_envs is not None:
        c["env"]["num_envs"] = args.num_envs
    if args.resume and not pathlib.Path(args.resume).exists():
        raise SystemExit(f"--resume {args.resume}: no such checkpoint")
    torch.set_num_threads(1)

    from rsl_rl.runners import OnPolicyRunner

    from kinecorr_client.rsl_rl import RslRlVecEnv

    e = c["env"]
    endpoint = e["endpoints"] or None
    try:
        env = RslRlVecEnv(e["num_envs"], endpoint=endpoint, seed=e["seed"], task_overrides=e["task_overrides"], device=c["runner"]["device"], server_args=("--config", str(ROOT / "configs/h1_imitation.toml")))
    except KinecorrTimeout as err:
        raise SystemExit(f"cannot reach the server at {endpoint}: {err}")
    try:
        runner = OnPolicyRunner(env, runner_config(c), log_dir=args.log_dir, device=c["runner"]["device"])
        if args.resume:
            try:
                runner.load(args.resume)
            except RuntimeError as err:
                raise SystemExit(f"--resume {args.resume}: the checkpoint does not fit this observation/action layout ({err})")
        runner.learn(num_learning_iterations=c["runner"]["max_iterations"])
        runner.save(str(pathlib.Path(args.log_dir) / f"model_{runner.current_learning_iteration}.pt"))
        runner.export_policy_to_jit(args.log_dir)
        runner.export_policy_to_onnx(args.log_dir)
        policy = runner.get_inference_policy(device=c["runner"]["device"])
        obs, total, lengths, done_count = env.get_observations(), 0.0, [], 0
        steps = torch.zeros(env.num_envs)
        with torch.inference_mode():
            for _ in range(100):
                obs, reward, dones, _ = env.step(policy(obs))
                total += float(reward.mean())
                steps += 1
                for k in torch.nonzero(dones).flatten().tolist():
                    lengths.append(float(steps[k]) * 0.02)
                    steps[k] = 0
        mean_len = sum(lengths) / len(lengths) if lengths else float(steps.mean()) * 0.02
        print(f"trained {c['runner']['max_iterations']} iterations (to iteration {runner.current_learning_iteration}); logs and checkpoints in {args.log_dir}")
        print(f"evaluation over 100 steps: mean reward {total / 100:.4f} per step, mean episode {mean_len:.2f} s")
    finally:
        env.close()


if __name__ == "__main__":
    main()
