"""The pinned evaluation (docs/training.md): a checkpoint, or the retargeted reference with a zero
residual, played with the mean action from evenly spaced phases of the clip, falls alone ending
an episode; its metrics, and env 0's rollout drawn as a GIF.
"""

import json
import pathlib
import tomllib

import numpy as np
import tomli_w
import torch

from kinecorr_client import protocol

from . import config, curves, draw, runner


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


def evaluate(checkpoint, c: dict, num_envs: int = 16, seconds: float | None = None, seed: int = 1000, endpoint=None, view=None) -> dict:
    """Plays `checkpoint` (None: the reference's own targets, zero residual) with the pinned
    evaluation; returns the metrics and env 0's rollout (for the GIF). `view` (a
    `rerun_view.RerunView`) gets env 0's every step until it falls."""
    env = runner.make_env(evaluation_config(c, reference=checkpoint is None), num_envs=num_envs, seed=seed, endpoint=endpoint)
    try:
        if checkpoint is None:
            zeros = torch.zeros(num_envs, env.num_actions)
            policy = lambda obs: zeros  # noqa: E731
        else:
            rsl = runner.make_runner(env, c)
            runner.load_checkpoint(rsl, checkpoint)
            policy = rsl.get_inference_policy(device=c["runner"]["device"])
        vec, dt = env.vec, env.vec.control_dt
        horizon = env.max_episode_length if seconds is None else min(env.max_episode_length, round(seconds / dt))
        ins = vec.inspect()
        clip = ins["clip"].copy()  # each env's clip for the whole evaluation (a fall ends its run)
        start_base, start_ref = ins["base"][:, :3].copy(), ins["reference_base"].copy()
        end_base, end_ref = start_base.copy(), start_ref.copy()
        alive = np.ones(num_envs, bool)
        fell, ended = np.zeros(num_envs, bool), np.zeros(num_envs, bool)
        steps, reward, error, d_c = (np.zeros(num_envs) for _ in range(4))
        cause, fall_phase = np.zeros(num_envs, np.uint8), np.full(num_envs, np.nan)
        rollout = {"robot": [ins["robot_nodes"][0].tolist()], "reference": [ins["reference_nodes"][0].tolist()]}
        if view is not None:
            view.log(0, dt, ins)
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
                    if view is not None:
                        terms = dict(zip(env.term_names, extras["terms"][0].tolist(), strict=True))
                        view.log(int(steps[0]), dt, ins, terms, float(rew[0]))
        measured = np.maximum(steps - ended, 1)  # states inspected after a step (a finished env's last is reset)
        walked = np.round(steps * dt, 6)  # one rounding for every figure: 35 x 0.02 is 0.7, not 0.7000000000000001
        metrics = {
            "checkpoint": "reference (zero residual)" if checkpoint is None else str(checkpoint),
            "envs": num_envs,
            "seed": seed,
            "horizon_s": horizon * dt,
            **episode_metrics(
                walked, fell, (cause, fall_phase), (start_base, end_base, start_ref, end_ref), (error / measured, d_c / measured, reward / np.maximum(steps, 1))
            ),
        }
        if len(vec.clips) > 1:
            per_env = {
                "seconds_walked": steps * dt,
                "falls": fell,
                "joint_error_cm": 100 * error / measured,
                "d_c_m": d_c / measured,
                "reward_per_step": reward / np.maximum(steps, 1),
            }
            metrics["per_clip"] = {
                name: {"envs": int((clip == k).sum())}
                | {key: (int(v[clip == k].sum()) if key == "falls" else float(v[clip == k].mean())) for key, v in per_env.items()}
                for k, name in enumerate(vec.clips)
                if (clip == k).any()
            }
        robot = config.path(c["env"].get("robot", ""))
        return {"metrics": metrics, "rollout": with_graphs(rollout, robot.stem if robot else "H1", dt, ins)}
    finally:
        env.close()


def with_graphs(rollout: dict, robot_name: str, dt: float, ins: dict) -> dict:
    """env 0's rollout (node positions per step) with what `write_gif` draws it by: the graphs'
    edges and X* (from an `Inspect` reply), the robot's name and the rate."""
    return rollout | dict(
        robot_name=robot_name,
        rate_hz=1.0 / dt,
        pairs=ins["pairs"].tolist(),
        robot_edges=ins["robot_edges"].tolist(),
        reference_edges=ins["reference_edges"].tolist(),
    )


def episode_metrics(walked, fell, falls, bases, per_step) -> dict:
    """The pinned evaluation's figures over its envs, whichever engine stepped them: seconds
    `walked` (rounded), falls (`fell`; their `cause` codes and clip phases), the forward distance
    of the base and of the reference (start and end x of each), and each env's per-step means of
    the matched-joint error (m), d_C (m) and reward."""
    cause, fall_phase = falls
    start_base, end_base, start_ref, end_ref = bases
    error, d_c, reward = per_step
    return {
        "seconds_walked": float(walked.mean()),
        "seconds_walked_median": float(np.median(walked)),
        "seconds_walked_min": float(walked.min()),
        "seconds_walked_per_start": walked.tolist(),
        "falls": int(fell.sum()),
        "distance_m": float((end_base[:, 0] - start_base[:, 0]).mean()),
        "reference_distance_m": float((end_ref[:, 0] - start_ref[:, 0]).mean()),
        "joint_error_cm": float((100 * error).mean()),
        "d_c_m": float(d_c.mean()),
        "reward_per_step": float(reward.mean()),
        # Falls by cause, and the clip phase at each fall in ten bins of the gait cycle.
        "falls_by_cause": {name: int((cause[fell] == code).sum()) for code, name in protocol.TERMINATIONS.items() if code},
        "fall_phase_histogram": np.histogram(fall_phase[fell], bins=10, range=(0.0, 1.0))[0].tolist(),
    }


def write_gif(rollout: dict, out, gif_seconds: float = 10.0) -> None:
    """env 0's rollout in draw.py's style: the person in blue over the simulated robot."""
    frames = round(gif_seconds * rollout["rate_hz"])
    poses = {
        "rate_hz": rollout["rate_hz"],
        "pairs": rollout["pairs"],
        "expert": {"frames": rollout["reference"][:frames], "edges": rollout["reference_edges"]},
        "learner": {"frames": rollout["robot"][:frames], "edges": rollout["robot_edges"]},
    }
    draw.gif(poses, str(out), fps=25, robot=f"{rollout.get('robot_name', 'H1')} (simulated, policy)")


def summary(m: dict) -> str:
    per_clip = "".join(
        f"\n  {name}: {c['envs']} envs, {c['seconds_walked']:.2f} s, falls {c['falls']}, joint error {c['joint_error_cm']:.1f} cm, d_C {c['d_c_m']:.2f} m"
        for name, c in m.get("per_clip", {}).items()
    )
    return (
        f"seconds walked: median {m['seconds_walked_median']:.2f}, mean {m['seconds_walked']:.2f} of {m['horizon_s']:.1f} (min {m['seconds_walked_min']:.2f}, falls {m['falls']}/{m['envs']}); "
        f"distance {m['distance_m']:.2f} m vs reference {m['reference_distance_m']:.2f} m; "
        f"joint error {m['joint_error_cm']:.1f} cm; d_C {m['d_c_m']:.2f} m; reward {m['reward_per_step']:.4f} per step; "
        f"falls by cause {m.get('falls_by_cause', {})}, fall phase in tenths of the cycle {m.get('fall_phase_histogram', [])}" + per_clip
    )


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
        print(
            f"wrote {out_dir / 'metrics.json'}, {out_dir / 'rollout.gif'}"
            + (f", {out_dir / 'curves.png'}" if written else " (no training logs for curves.png)")
        )
    return m
