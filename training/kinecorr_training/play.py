"""Plays a checkpoint deterministically and reports how well H1 walks.

Usage: kinecorr-play (python -m kinecorr_training.play) CHECKPOINT [--config train_config.json|train.toml]
           [--envs 16] [--seconds S] [--seed 1000] [--out DIR] [--endpoint ENDPOINT] [--rrd FILE] [--rerun URL]
       kinecorr-play --reference [--config train.toml] ...   (the retargeted reference's targets, zero residual)
       kinecorr-play --engine mujoco CHECKPOINT [--contract contract.json] ...   (the policy in MuJoCo)

The pinned evaluation (docs/training.md): the task as trained, except that env k of the `--envs`
envs starts at phase k / envs of the clip (`reset_phase = "spread"`) and only falls end an episode
(any tracking termination `termination.max_d_c` is off); each env plays one episode (the task's
20 s, or --seconds) with the policy's mean action; env k is seeded seed + k, so a run is
reproducible. Reported, over the envs:
  seconds walked before a fall (mean, median, min), falls by cause and the clip phase at each,
  forward distance of the robot's base (m) against the reference's over the same frames,
  mean matched-joint position error (cm, over X*'s pairs; the retargeted reference itself is
  about 7 cm off, see docs/motion.md), d_C and the reward per step.
Writes metrics.json, rollout.gif (env 0: H1 in grey, the reference person in blue, X* yellow)
and curves.png (from the TensorBoard logs next to the checkpoint) into --out (default: the
checkpoint's folder). The config defaults to the train_config.json saved next to the checkpoint.
--rrd FILE saves env 0's rollout as a Rerun recording and --rerun URL streams it to a viewer
(robot, person and X* in 3D, the reward terms and d_C over time; rerun-sdk, docs/training.md).
--engine mujoco plays the same evaluation with MuJoCo stepping the robot under the deployment
contract's PD and rates, the server observing and scoring each MuJoCo state with the task's own
code (sim_to_sim.py; needs `pip install mujoco`); writes metrics_mujoco.json and
rollout_mujoco.gif, with each joint's closed-loop divergence from rapier over the first 2 s.
--contract checks a shipped contract.json against the served task first (the one beside the
checkpoint, when there is one).
"""

import argparse
import json
import pathlib

import torch

from . import config, evaluate


def main() -> None:
    ap = argparse.ArgumentParser(prog="kinecorr-play", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint", nargs="?")
    ap.add_argument("--reference", action="store_true", help="play the retargeted reference's targets (zero residual) instead of a checkpoint")
    ap.add_argument("--config", help="train_config.json or a train TOML (default: the one next to the checkpoint; configs/train_walk.toml with --reference)")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--seconds", type=float, help="stop after this long (default: the task's episode length)")
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--endpoint", help="a running server (default: the config's, else a local server)")
    ap.add_argument("--out", help="output folder (default: the checkpoint's)")
    ap.add_argument("--engine", choices=("rapier", "mujoco"), default="rapier", help="the engine that steps the robot (default: the server's rapier)")
    ap.add_argument(
        "--policy",
        choices=("auto", "onnx", "torch"),
        default="auto",
        help="with --engine mujoco: what drives MuJoCo's robot: the ONNX export beside the checkpoint through onnxruntime (auto: when it and contract.json are there), or the checkpoint's actor",
    )
    ap.add_argument(
        "--integrator",
        default="implicitfast",
        help="with --engine mujoco: MuJoCo's integrator (default implicitfast: the task's PD is implicit; Euler is MuJoCo's legacy default)",
    )
    ap.add_argument(
        "--contract", help="with --engine mujoco: a deployment contract to check against the served task (default: contract.json beside the checkpoint, if any)"
    )
    ap.add_argument("--rrd", help="also save env 0's rollout as a Rerun recording (robot, person, X*, reward terms); needs rerun-sdk")
    ap.add_argument("--rerun", metavar="URL", help="also stream env 0's rollout to a running Rerun viewer (its gRPC URL)")
    args = ap.parse_args()
    if args.reference == (args.checkpoint is not None):
        raise SystemExit("give a checkpoint or --reference, not both or neither")
    if args.checkpoint is not None and not pathlib.Path(args.checkpoint).exists():
        raise SystemExit(f"checkpoint {args.checkpoint}: no such file")
    if args.envs < 1:
        raise SystemExit(f"--envs {args.envs}: expected at least 1")
    if args.reference:
        c = config.config_for(None, args.config or config.ROOT / "configs/train_walk.toml")
        if args.out is None:
            raise SystemExit("--reference needs --out")
    else:
        c = config.config_for(args.checkpoint, args.config)
    torch.set_num_threads(1)
    if args.engine == "mujoco":
        if args.reference or args.rrd or args.rerun:
            raise SystemExit("--engine mujoco plays a checkpoint (no --reference, --rrd or --rerun)")
        from . import sim_to_sim

        beside = pathlib.Path(args.checkpoint).parent / "contract.json"
        path = pathlib.Path(args.contract) if args.contract else (beside if beside.exists() else None)
        if path is not None and not path.exists():
            raise SystemExit(f"contract {path}: no such file")
        given = json.loads(path.read_text()) if path is not None else None
        onnx = pathlib.Path(args.checkpoint).parent / "policy.onnx"
        if args.policy == "onnx" and not onnx.exists():
            raise SystemExit(f"--policy onnx: no {onnx} beside the checkpoint (kinecorr-ship writes one)")
        onnx = onnx if args.policy == "onnx" or (args.policy == "auto" and onnx.exists() and given is not None) else None
        result = sim_to_sim.evaluate_mujoco(
            args.checkpoint,
            c,
            num_envs=args.envs,
            seconds=args.seconds,
            seed=args.seed,
            endpoint=args.endpoint,
            contract=given,
            integrator=args.integrator,
            onnx=onnx,
        )
        sim_to_sim.report(result, pathlib.Path(args.out or pathlib.Path(args.checkpoint).parent))
        return
    view = None
    if args.rrd or args.rerun:
        from .rerun_view import RerunView

        view = RerunView(rrd=args.rrd, connect=args.rerun)
    try:
        result = evaluate.evaluate(args.checkpoint, c, num_envs=args.envs, seconds=args.seconds, seed=args.seed, endpoint=args.endpoint, view=view)
    finally:
        if view is not None:
            view.close()
    if args.rrd:
        print(f"wrote {args.rrd} (open it with `rerun {args.rrd}`)")
    evaluate.report(result, pathlib.Path(args.out or pathlib.Path(args.checkpoint).parent))


if __name__ == "__main__":
    main()
