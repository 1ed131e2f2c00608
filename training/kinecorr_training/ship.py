"""Ships a trained walking policy: the checkpoint (observation normalisation included), its ONNX
export, the training config, the pinned evaluation's metrics and the learning curves, into a
`models/` folder with a model card.

Usage: kinecorr-ship (python -m kinecorr_training.ship) CHECKPOINT [--out models/h1_walk] [--commit REV]

The pinned evaluation is kinecorr-play's (16 starts at evenly spaced phases, 20 s, mean action, falls
only). The rollout GIF is written to the cache, not to the folder: it draws the third-party walk.
"""

import argparse
import json
import pathlib
import shutil

import torch

from . import config, curves, evaluate, runner


def main() -> None:
    ap = argparse.ArgumentParser(prog="kinecorr-ship", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("--out", default=str(config.ROOT / "models/h1_walk"))
    ap.add_argument("--commit", default="", help="the commit the run trained at")
    args = ap.parse_args()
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
    (out / "train_config.json").write_text(json.dumps(c, indent=1))
    env = runner.make_env(c, num_envs=1)
    try:
        rsl = runner.make_runner(env, c)
        runner.load_checkpoint(rsl, out / "model.pt")
        rsl.export_policy_to_onnx(str(out))
    finally:
        env.close()
    result = evaluate.evaluate(out / "model.pt", c)
    m = result["metrics"]
    m["checkpoint"] = "models/h1_walk/model.pt"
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
        f"shipped to {out}: model.pt ({(out / 'model.pt').stat().st_size / 1e6:.1f} MB), policy.onnx, train_config.json, metrics.json, curves.png, progress.png"
    )


if __name__ == "__main__":
    main()
