"""Ships a trained walking policy: the checkpoint (observation normalisation included), its ONNX
export, its deployment contract (`contract.json`: joint order, PD gains and limits, rates, the
action rule, the observation term by term, the reference, the ONNX tensor names; `kinecorr
contract`'s, for the training config's task), the training config, the pinned evaluation's metrics
and the learning curves, into a `models/` folder with a model card.

Usage: kinecorr-ship (python -m kinecorr_training.ship) CHECKPOINT [--out models/h1_walk] [--commit REV]
       kinecorr-ship --contract-only FOLDER    (re)writes a shipped folder's contract.json

The pinned evaluation is kinecorr-play's (16 starts at evenly spaced phases, 20 s, mean action, falls
only). The rollout GIF is written to the cache, not to the folder: it draws the third-party walk.
"""

import argparse
import json
import pathlib
import shutil
import subprocess

import torch

from . import config, curves, evaluate, runner


def task_contract(c: dict) -> dict:
    """The deployment contract of the task config `c` serves, as `kinecorr contract` reads it
    off the task the server steps."""
    from kinecorr_client.server import find_binary

    e = c["env"]
    cmd = [find_binary(), "contract", "--task-overrides", e["task_overrides"]]
    for flag, key in (("--robot", "robot"), ("--config", "task_config"), ("--retarget-config", "retarget_config")):
        # (A config from before a key existed lacks it: the built-in file.)
        if config.path(e.get(key, "")):
            cmd += [flag, str(config.path(e[key]))]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        raise SystemExit(f"kinecorr contract failed: {r.stderr.strip()}")
    return json.loads(r.stdout)


def contract(c: dict, folder: pathlib.Path) -> dict:
    """`task_contract(c)` with the ONNX export's tensor names; written to FOLDER/contract.json."""
    out = task_contract(c)
    import onnx

    model = onnx.load(str(folder / "policy.onnx"), load_external_data=False)
    (inp,), (outp,) = model.graph.input, model.graph.output
    width = [d.dim_value for d in inp.type.tensor_type.shape.dim][-1]
    if width != out["observation"]["size"]:
        raise SystemExit(f"{folder / 'policy.onnx'} takes {width} values, the task's observation has {out['observation']['size']}: not this task's policy")
    out["onnx"] = {"file": "policy.onnx", "input": inp.name, "output": outp.name, "observation_normalisation": "inside the graph"}
    (folder / "contract.json").write_text(json.dumps(out, indent=1) + "\n")
    return out


def portable(c: dict) -> dict:
    """The train config as shipped: a robot URDF under the user's home written from `~` (a
    third-party description fetched into the cache is not shipped, and the home differs)."""
    c = json.loads(json.dumps(c))
    robot = c["env"].get("robot", "")
    home = pathlib.Path.home()
    if robot and pathlib.Path(robot).is_relative_to(home):
        c["env"]["robot"] = str("~" / pathlib.Path(robot).relative_to(home))
    return c


def main() -> None:
    ap = argparse.ArgumentParser(prog="kinecorr-ship", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint", nargs="?")
    ap.add_argument("--out", default=str(config.ROOT / "models/h1_walk"))
    ap.add_argument("--commit", default="", help="the commit the run trained at")
    ap.add_argument("--contract-only", metavar="FOLDER", help="only (re)write FOLDER/contract.json from its train_config.json and policy.onnx")
    args = ap.parse_args()
    if args.contract_only:
        folder = pathlib.Path(args.contract_only)
        contract(json.loads((folder / "train_config.json").read_text()), folder)
        print(f"wrote {folder / 'contract.json'}")
        return
    if not args.checkpoint:
        ap.error("CHECKPOINT is required (or --contract-only FOLDER)")
    ckpt = pathlib.Path(args.checkpoint)
    if not ckpt.exists():
        raise SystemExit(f"checkpoint {ckpt}: no such file")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    c = config.config_for(ckpt)
    torch.set_num_threads(1)
    # The whole checkpoint (the optimiser state too: training can resume from it).
    shutil.copy(ckpt, out / "model.pt")
    state = torch.load(ckpt, map_location="cpu", weights_only=False)
    (out / "train_config.json").write_text(json.dumps(portable(c), indent=1))
    env = runner.make_env(c, num_envs=1)
    try:
        rsl = runner.make_runner(env, c)
        runner.load_checkpoint(rsl, out / "model.pt")
        rsl.export_policy_to_onnx(str(out))
    finally:
        env.close()
    contract(c, out)
    result = evaluate.evaluate(out / "model.pt", c)
    m = result["metrics"]
    shipped = (out / "model.pt").resolve()
    m["checkpoint"] = str(shipped.relative_to(config.ROOT) if shipped.is_relative_to(config.ROOT) else shipped)
    m["iteration"] = int(state.get("iter", 0))
    steps_per_iteration = c["env"]["num_envs"] * c["runner"]["num_steps_per_env"]
    m["env_steps"] = m["iteration"] * steps_per_iteration
    m["commit"] = args.commit
    (out / "metrics.json").write_text(json.dumps(m, indent=1))
    gif_dir = config.DEFAULT_OUT / "shipped"
    gif_dir.mkdir(parents=True, exist_ok=True)
    evaluate.write_gif(result["rollout"], gif_dir / "rollout.gif")
    logs = ckpt.parent
    curves.plot(logs, out / "curves.png")
    curves.progress(logs, out / "progress.png", steps_per_iteration)
    print("evaluation:", evaluate.summary(m))
    print(
        f"shipped to {out}: model.pt ({(out / 'model.pt').stat().st_size / 1e6:.1f} MB), policy.onnx, contract.json, train_config.json, metrics.json, curves.png, progress.png"
    )


if __name__ == "__main__":
    main()
