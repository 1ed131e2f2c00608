"""Where a training iteration's time goes (issue 29): rsl-rl's PPO on the walking run's config
(configs/train_walk.toml: 256 envs x 32 steps = 8,192 env-steps per iteration) against a local
server, each part of the iteration timed by the trainer's own breakdown (`timing.jsonl`,
training/kinecorr_training/timing.py: the runner's calls wrapped), then the same batch
stepped in-process by bench-sim in the same run (physics, reward and observation, no transport)
as the anchor.

Usage: bench.py KINECORR_BIN BENCH_SIM MOTION_DIR [--iterations 4] [--config configs/train_walk.toml]
Prints a table; writes the figures as JSON to ~/.cache/kinecorr/bench/train.json.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

import torch

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("kinecorr_bin")
    ap.add_argument("bench_sim")
    ap.add_argument("motion_dir")
    ap.add_argument("--iterations", type=int, default=4, help="timed iterations (one more runs first, untimed)")
    ap.add_argument("--config", default=str(ROOT / "configs/train_walk.toml"))
    ap.add_argument("--update-threads", type=int, help="torch threads during the PPO update (default: the config's runner.update_threads)")
    args = ap.parse_args()
    os.environ["KINECORR_BIN"] = args.kinecorr_bin
    from kinecorr_training import config, runner

    torch.set_num_threads(1)
    c = config.load_config(args.config)
    c["runner"]["max_iterations"] = 1
    if args.update_threads is not None:
        c["runner"]["update_threads"] = args.update_threads
    envs, steps = c["env"]["num_envs"], c["runner"]["num_steps_per_env"]
    env = runner.make_env(c)
    names = {
        "env_step_s": "env step (server + transport)",
        "inference_s": "policy inference",
        "storage_s": "rollout storage",
        "returns_s": "returns (GAE)",
        "update_s": "PPO update",
        "logging_s": "logging",
        "checkpoint_s": "logging",
    }
    rows = []
    try:
        with tempfile.TemporaryDirectory() as logs:
            rsl = runner.make_runner(env, c, logs)
            for _ in range(args.iterations + 1):
                rsl.learn(num_learning_iterations=1)
            timed = [json.loads(line) for line in (pathlib.Path(logs) / "timing.jsonl").read_text().splitlines()]
            for t in timed[1:]:  # the first one warms caches and the allocator
                row = {"total": t["wall_s"]}
                for key, name in names.items():
                    row[name] = row.get(name, 0.0) + t[key]
                rows.append(row)
    finally:
        env.close()
    # The same batch in-process, after the server has stopped (no competition for the cores).
    r = subprocess.run([args.bench_sim, args.motion_dir, "inprocess", str(envs), str(steps * 4)], capture_output=True, text=True, timeout=600, check=True)
    inproc_us = json.loads(r.stdout)["median_step_us"]
    med = {k: statistics.median(row.get(k, 0.0) for row in rows) for k in rows[0]}
    parts = [k for k in med if k != "total"]
    other = med["total"] - sum(med[k] for k in parts)
    env_step = med["env step (server + transport)"] / steps
    epochs, batches = c["algorithm"]["num_learning_epochs"], c["algorithm"]["num_mini_batches"]
    out = {
        "envs": envs,
        "steps_per_env": steps,
        "env_steps_per_iteration": envs * steps,
        "iterations_timed": len(rows),
        "iteration_s": med["total"],
        "parts_s": {k: med[k] for k in parts} | {"other (runner loop, bookkeeping)": other},
        "env_step_ms": 1000 * env_step,
        "inprocess_step_ms": inproc_us / 1000,
        "transport_and_client_ms": 1000 * env_step - inproc_us / 1000,
        "ppo_minibatch_ms": 1000 * med["PPO update"] / (epochs * batches),
        "ppo_epochs": epochs,
        "ppo_minibatches": batches,
        "update_threads": c["runner"]["update_threads"],
        "training_env_steps_per_s": envs * steps / med["total"],
        "collection_env_steps_per_s": envs / env_step,
        "inprocess_env_steps_per_s": envs / (inproc_us / 1e6),
    }
    print(f"one iteration ({envs} envs x {steps} steps = {envs * steps} env-steps; median of {len(rows)}): {med['total']:.2f} s")
    for k, v in out["parts_s"].items():
        print(f"  {k:<36} {v:7.3f} s  {100 * v / med['total']:5.1f}%")
    print(
        f"  per env step: {out['env_step_ms']:.2f} ms remote, of which {out['inprocess_step_ms']:.2f} ms the batch in-process "
        f"(physics, reward, observation) and {out['transport_and_client_ms']:.2f} ms transport and the client"
    )
    print(f"  PPO: {epochs} epochs x {batches} mini-batches, {out['ppo_minibatch_ms']:.1f} ms each, on {c['runner']['update_threads']} torch threads")
    print(
        f"env-steps/s: training {out['training_env_steps_per_s']:.0f}, collection alone {out['collection_env_steps_per_s']:.0f}, "
        f"the batch in-process {out['inprocess_env_steps_per_s']:.0f} (anchor): training at {100 * out['training_env_steps_per_s'] / out['inprocess_env_steps_per_s']:.0f}% of it"
    )
    dest = pathlib.Path(os.environ.get("KINECORR_CACHE", pathlib.Path.home() / ".cache/kinecorr")) / "bench/train.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text(json.dumps(out, indent=1))
    print(f"wrote {dest}")


if __name__ == "__main__":
    sys.exit(main())
