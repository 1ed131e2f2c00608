"""Plays a checkpoint deterministically and reports how well H1 walks.

Usage: play.py CHECKPOINT [--config train_config.json|train.toml] [--envs 16] [--seconds S]
               [--seed 1000] [--out DIR] [--endpoint ENDPOINT]
       play.py --reference [--config train.toml] ...   (the retargeted reference's targets, zero residual)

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
"""

import argparse
import json
import pathlib
import sys
import tomllib

import numpy as np
import tomli_w
import torch

import common
import curves

sys.path.insert(0, str(common.ROOT / "scripts"))
import draw  # noqa: E402
from kinecorr_client import protocol  # noqa: E402


def config_for(checkpoint, config=None) -> dict:
    """The training config of `checkpoint`: `config` if given, else the one saved beside it."""
    if config is None:
        saved = pathlib.Path(checkpoint).parent / "train_config.json"
        if not saved.exists():
            raise SystemExit(f"no train_config.json next to {checkpoint}: pass --config")
        return json.loads(saved.read_text())
    if str(config).endswith(".json"):
        return json.loads(pathlib.Path(config).read_text())
    return common.load_config(config)


def matched_error(ins: dict) -> np.ndarray:
    """Mean distance over X*'s pairs per env, metres."""
    i, a = ins["pairs"][:, 0], ins["pairs"][:, 1]
    return np.linalg.norm(ins["reference_nodes"][:, i] - ins["robot_nodes"][:, a], axis=-1).mean(axis=1)


def evaluation_config(c: dict, reference: bool = False) -> dict:
    """`c` for the pinned evaluation: starts at evenly spaced phases, falls alone end episodes;
    `reference` makes actions corrections to the retargeted reference (played with zeros)."""
    task = tomllib.loads(c["env"]["task_overrides"])
    task.get("termination", {}).pop("max_d_c", None)
    task["reset_phase"] = "spread"
    if reference:
        task["action_offset"] = "reference"
    return {**c, "env": {**c["env"], "task_overrides": tomli_w.dumps(task)}}


def evaluate(checkpoint, c: dict, num_envs: int = 16, seconds: float | None = None, seed: int = 1000, endpoint=None) -> dict:
    """Plays `checkpoint` (None: the reference's own targets, zero residual) with the pinned
    evaluation; returns the metrics and env 0's rollout (for the GIF)."""
    env = common.make_env(evaluation_config(c, reference=checkpoint is None), num_envs=num_envs, seed=seed, endpoint=endpoint)
    try:
        if checkpoint is None:
            zeros = torch.zeros(num_envs, env.num_actions)
            policy = lambda obs: zeros  # noqa: E731
        else:
            runner = common.make_runner(env, c)
            common.load_checkpoint(runner, checkpoint)
            policy = runner.get_inference_policy(device=c["runner"]["device"])
        vec, dt = env.vec, env.vec.control_dt
        horizon = env.max_episode_length if seconds is None else min(env.max_episode_length, round(seconds / dt))
        ins = vec.inspect()
        start_base, start_ref = ins["base"][:, :3].copy(), ins["reference_base"].copy()
        end_base, end_ref = start_base.copy(), start_ref.copy()
        alive = np.ones(num_envs, bool)
        fell, ended = np.zeros(num_envs, bool), np.zeros(num_envs, bool)
        steps, reward, error, d_c = (np.zeros(num_envs) for _ in range(4))
        cause, fall_phase = np.zeros(num_envs, np.uint8), np.full(num_envs, np.nan)
        rollout = {"robot": [ins["robot_nodes"][0].tolist()], "reference": [ins["reference_nodes"][0].tolist()]}
        obs = env.get_observations()
        with torch.inference_mode():
            for _ in range(horizon):
                obs, rew, dones, extras = env.step(policy(obs))
                done = dones.numpy().astype(bool)
                reward[alive] += rew.numpy()[alive]
                steps[alive] += 1
                falls_now = alive & done & ~extras["time_outs"].numpy().astype(bool)
                cause[falls_now] = extras["termination"][falls_now]
                fall_phase[falls_now] = extras["phase"][falls_now]
                fell |= falls_now
                ended |= alive & done
                alive &= ~done
                if not alive.any():
                    break
                ins = vec.inspect()  # envs that just finished were reset by the server: skip them
                error[alive] += matched_error(ins)[alive]
                d_c[alive] += ins["d_c"][alive]
                end_base[alive], end_ref[alive] = ins["base"][alive, :3], ins["reference_base"][alive]
                if alive[0]:
                    rollout["robot"].append(ins["robot_nodes"][0].tolist())
                    rollout["reference"].append(ins["reference_nodes"][0].tolist())
        measured = np.maximum(steps - ended, 1)  # states inspected after a step (a finished env's last is reset)
        metrics = {
            "checkpoint": "reference (zero residual)" if checkpoint is None else str(checkpoint),
            "envs": num_envs,
            "seed": seed,
            "horizon_s": horizon * dt,
            "seconds_walked": float((steps * dt).mean()),
            "seconds_walked_median": float(np.median(steps * dt)),
            "seconds_walked_min": float((steps * dt).min()),
            "seconds_walked_per_start": (steps * dt).round(2).tolist(),
            "falls": int(fell.sum()),
            "distance_m": float((end_base[:, 0] - start_base[:, 0]).mean()),
            "reference_distance_m": float((end_ref[:, 0] - start_ref[:, 0]).mean()),
            "joint_error_cm": float((100 * error / measured).mean()),
            "d_c_m": float((d_c / measured).mean()),
            "reward_per_step": float((reward / np.maximum(steps, 1)).mean()),
            # Falls by cause, and the clip phase at each fall in ten bins of the gait cycle.
            "falls_by_cause": {name: int((cause[fell] == code).sum()) for code, name in protocol.TERMINATIONS.items() if code},
            "fall_phase_histogram": np.histogram(fall_phase[fell], bins=10, range=(0.0, 1.0))[0].tolist(),
        }
        rollout.update(rate_hz=1.0 / dt, pairs=ins["pairs"].tolist(), robot_edges=ins["robot_edges"].tolist(), reference_edges=ins["reference_edges"].tolist())
        return {"metrics": metrics, "rollout": rollout}
    finally:
        env.close()


def write_gif(rollout: dict, out, gif_seconds: float = 10.0) -> None:
    """env 0's rollout in draw.py's style: the person in blue over the simulated H1."""
    frames = round(gif_seconds * rollout["rate_hz"])
    poses = {
        "rate_hz": rollout["rate_hz"],
        "pairs": rollout["pairs"],
        "expert": {"frames": rollout["reference"][:frames], "edges": rollout["reference_edges"]},
        "learner": {"frames": rollout["robot"][:frames], "edges": rollout["robot_edges"]},
    }
    draw.gif(poses, str(out), fps=25, robot="H1 (simulated, policy)")


def summary(m: dict) -> str:
    return (f"seconds walked: median {m['seconds_walked_median']:.2f}, mean {m['seconds_walked']:.2f} of {m['horizon_s']:.1f} (min {m['seconds_walked_min']:.2f}, falls {m['falls']}/{m['envs']}); "
            f"distance {m['distance_m']:.2f} m vs reference {m['reference_distance_m']:.2f} m; "
            f"joint error {m['joint_error_cm']:.1f} cm; d_C {m['d_c_m']:.2f} m; reward {m['reward_per_step']:.4f} per step; "
            f"falls by cause {m.get('falls_by_cause', {})}, fall phase in tenths of the cycle {m.get('fall_phase_histogram', [])}")


def report(result: dict, out_dir: pathlib.Path, log_dir=None, pictures: bool = True) -> dict:
    """Prints the metrics and writes metrics.json, rollout.gif and curves.png into `out_dir`."""
    out_dir.mkdir(parents=True, exist_ok=True)
    m = result["metrics"]
    (out_dir / "metrics.json").write_text(json.dumps(m, indent=1))
    print("evaluation:", summary(m))
    if pictures:
        write_gif(result["rollout"], out_dir / "rollout.gif")
        logs = log_dir or (pathlib.Path(m["checkpoint"]).parent if pathlib.Path(m["checkpoint"]).exists() else None)
        written = logs is not None and curves.plot(logs, out_dir / "curves.png")
        print(f"wrote {out_dir / 'metrics.json'}, {out_dir / 'rollout.gif'}" + (f", {out_dir / 'curves.png'}" if written else " (no training logs for curves.png)"))
    return m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint", nargs="?")
    ap.add_argument("--reference", action="store_true", help="play the retargeted reference's targets (zero residual) instead of a checkpoint")
    ap.add_argument("--config", help="train_config.json or a train TOML (default: the one next to the checkpoint; configs/train_walk.toml with --reference)")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--seconds", type=float, help="stop after this long (default: the task's episode length)")
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--endpoint", help="a running server (default: the config's, else a local server)")
    ap.add_argument("--out", help="output folder (default: the checkpoint's)")
    args = ap.parse_args()
    if args.reference == (args.checkpoint is not None):
        raise SystemExit("give a checkpoint or --reference, not both or neither")
    if args.checkpoint is not None and not pathlib.Path(args.checkpoint).exists():
        raise SystemExit(f"checkpoint {args.checkpoint}: no such file")
    if args.envs < 1:
        raise SystemExit(f"--envs {args.envs}: expected at least 1")
    if args.reference:
        c = config_for(None, args.config or common.ROOT / "configs/train_walk.toml")
        if args.out is None:
            raise SystemExit("--reference needs --out")
    else:
        c = config_for(args.checkpoint, args.config)
    torch.set_num_threads(1)
    result = evaluate(args.checkpoint, c, num_envs=args.envs, seconds=args.seconds, seed=args.seed, endpoint=args.endpoint)
    report(result, pathlib.Path(args.out or pathlib.Path(args.checkpoint).parent))


if __name__ == "__main__":
    main()
