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

import torch

from common import DEFAULT_OUT, ROOT, load_checkpoint, load_config, make_env, make_runner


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
