"""PPO (rsl-rl's OnPolicyRunner) on the Kinecorr H1 imitation task through the remote env.

Usage: kinecorr-train (python -m kinecorr_training.train) [--config configs/train.toml]
           [--log-dir DIR] [--resume CHECKPOINT] [--iterations N] [--num-envs N] [--no-eval]
           [--rerun URL | --rrd FILE] [--rerun-every 5]

Writes TensorBoard logs, the resolved config (`train_config.json`) and checkpoints
(`model_<it>.pt`, observation normalisation included) into the log dir, exports the policy to
TorchScript (`policy.pt`) and ONNX (`policy.onnx`), then evaluates the final checkpoint the way
kinecorr-play does (metrics, rollout GIF, training curves PNG) unless --no-eval.
"""

import argparse
import pathlib

import torch

from . import config, evaluate, runner


def main() -> None:
    ap = argparse.ArgumentParser(prog="kinecorr-train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default=str(config.ROOT / "configs/train.toml"))
    ap.add_argument("--log-dir", default=str(config.DEFAULT_OUT / "train"))
    ap.add_argument("--resume")
    ap.add_argument("--iterations", type=int)
    ap.add_argument("--num-envs", type=int)
    ap.add_argument("--no-eval", action="store_true", help="skip the evaluation of the final checkpoint")
    ap.add_argument("--rerun", metavar="URL", help="stream env 0 live to a running Rerun viewer (its gRPC URL); needs rerun-sdk")
    ap.add_argument("--rrd", help="save the live view of env 0 as a Rerun recording instead (or as well)")
    ap.add_argument("--rerun-every", type=int, default=5, help="log env 0 every N env steps (default 5: an inspection costs about a step)")
    args = ap.parse_args()
    c = config.load_config(args.config)
    if args.iterations is not None:
        c["runner"]["max_iterations"] = args.iterations
    if args.num_envs is not None:
        c["env"]["num_envs"] = args.num_envs
    if args.resume and not pathlib.Path(args.resume).exists():
        raise SystemExit(f"--resume {args.resume}: no such checkpoint")
    torch.set_num_threads(1)
    view = None
    if args.rerun or args.rrd:
        from .rerun_view import RerunView

        view = RerunView(rrd=args.rrd, connect=args.rerun, app_id="kinecorr-train")
    try:
        final = runner.train(c, args.log_dir, resume=args.resume, view=view, view_every=args.rerun_every)
    finally:
        if view is not None:
            view.close()
    if not args.no_eval:
        evaluate.report(evaluate.evaluate(final, c), pathlib.Path(args.log_dir))


if __name__ == "__main__":
    main()
