"""Reward-shaping sweep: one short training per setting, each in its own session on one server,
then kinecorr-play's evaluation of each; writes a table of the metrics.

Usage: kinecorr-sweep (python -m kinecorr_training.sweep) [--sweep configs/sweep.toml] [--out DIR] [--iterations N] [--endpoint E]

The sweep file names a base training config, the iterations per setting and a list of
`[[setting]]` entries, each a `name` and a `task` table merged over the base config's task
overrides (reward weights, sigma, any task key). Writes DIR/<name>/ (logs, checkpoints,
metrics.json) and DIR/sweep.md and DIR/sweep.csv. With no endpoint one local server is started
for the whole sweep.
"""

import argparse
import csv
import json
import pathlib
import time
import tomllib

import tomli_w
import torch

from kinecorr_client import LocalServer

from . import config, evaluate, runner

KEYS = {"train_config": str, "iterations": int, "eval_envs": int, "eval_seconds": float, "setting": list}
SETTING_KEYS = {"name": str, "task": dict}
COLUMNS = [
    "setting",
    "task overrides",
    "seconds walked",
    "falls",
    "distance (m)",
    "reference distance (m)",
    "joint error (cm)",
    "d_C (m)",
    "reward/step",
    "train s",
]


def load_sweep(path) -> dict:
    """The checked sweep file: unknown keys, wrong types, duplicate names are errors."""
    path = pathlib.Path(path)
    if not path.exists():
        raise SystemExit(f"sweep file {path}: no such file")
    s = tomllib.loads(path.read_text())
    for key, value in s.items():
        if key not in KEYS:
            raise SystemExit(f"sweep {path}: unknown key {key!r}; expected one of {sorted(KEYS)}")
        ok = isinstance(value, KEYS[key]) or (KEYS[key] is float and isinstance(value, int))
        if not ok or isinstance(value, bool):
            raise SystemExit(f"sweep {path}: {key} = {value!r}: expected a {KEYS[key].__name__}")
    missing = [k for k in ("train_config", "iterations", "setting") if k not in s]
    if missing:
        raise SystemExit(f"sweep {path}: missing {missing}")
    names = set()
    for k, setting in enumerate(s["setting"]):
        for key, value in setting.items():
            if key not in SETTING_KEYS:
                raise SystemExit(f"sweep {path}: setting {k}: unknown key {key!r}; expected one of {sorted(SETTING_KEYS)}")
            if not isinstance(value, SETTING_KEYS[key]):
                raise SystemExit(f"sweep {path}: setting {k}: {key} must be a {SETTING_KEYS[key].__name__}")
        name = setting.get("name", "")
        if not name or "/" in name or name in names:
            raise SystemExit(f"sweep {path}: setting {k}: a unique name without '/' is required (got {name!r})")
        names.add(name)
    return s


def merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def overrides(base_text: str, task: dict) -> str:
    return tomli_w.dumps(merge(tomllib.loads(base_text), task))


def table(rows: list[dict]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append("| " + " | ".join(str(r[c]) for c in COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(prog="kinecorr-sweep", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", default=str(config.ROOT / "configs/sweep.toml"))
    ap.add_argument("--out", default=str(config.DEFAULT_OUT / "sweep"))
    ap.add_argument("--iterations", type=int, help="overrides the sweep file's")
    ap.add_argument("--num-envs", type=int, help="overrides the base config's")
    ap.add_argument("--endpoint", help="a running server (default: one local server for the sweep)")
    args = ap.parse_args()
    s = load_sweep(args.sweep)
    base = config.load_config(config.ROOT / s["train_config"])
    base["runner"]["max_iterations"] = args.iterations or s["iterations"]
    if args.num_envs:
        base["env"]["num_envs"] = args.num_envs
    runs = []
    for setting in s["setting"]:
        c = json.loads(json.dumps(base))
        c["env"]["task_overrides"] = overrides(base["env"]["task_overrides"], setting.get("task", {}))
        runs.append((setting["name"], c, json.dumps(setting.get("task", {}), separators=(",", ":"))))
    torch.set_num_threads(1)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    server = None if args.endpoint else LocalServer("--config", str(config.TASK_CONFIG))
    endpoint = args.endpoint or server.endpoint
    rows = []
    try:
        for name, c, task in runs:
            print(f"== {name}: {task}", flush=True)
            start = time.perf_counter()
            final = runner.train(c, out / name, endpoint=endpoint)
            seconds = time.perf_counter() - start
            result = evaluate.evaluate(final, c, num_envs=s.get("eval_envs", 8), seconds=s.get("eval_seconds"), endpoint=endpoint)
            m = evaluate.report(result, out / name, pictures=False)
            rows.append(
                {
                    "setting": name,
                    "task overrides": f"`{task}`",
                    "seconds walked": f"{m['seconds_walked']:.2f}",
                    "falls": f"{m['falls']}/{m['envs']}",
                    "distance (m)": f"{m['distance_m']:.2f}",
                    "reference distance (m)": f"{m['reference_distance_m']:.2f}",
                    "joint error (cm)": f"{m['joint_error_cm']:.1f}",
                    "d_C (m)": f"{m['d_c_m']:.2f}",
                    "reward/step": f"{m['reward_per_step']:.4f}",
                    "train s": f"{seconds:.0f}",
                }
            )
    finally:
        if server is not None:
            server.close()
    (out / "sweep.md").write_text(table(rows))
    with open(out / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    print(table(rows), end="")
    print(f"wrote {out / 'sweep.md'} and {out / 'sweep.csv'}")


if __name__ == "__main__":
    main()
