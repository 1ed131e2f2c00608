"""Training curves from rsl-rl's TensorBoard logs: mean return, episode length, each reward
term's value and the policy's action std against the iteration, one PNG; and (`progress`) the
episode length against env-steps and against wall time.

Usage: kinecorr-curves (python -m kinecorr_training.curves) LOG_DIR [OUT.png]   (default OUT: LOG_DIR/curves.png)
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402


def scalars(log_dir, wall: bool = False) -> dict[str, tuple[list, list[float]]]:
    """Every scalar series in the event files under `log_dir` (resumed runs append), by
    iteration, or by (iteration, wall time) with `wall`."""
    out: dict[str, tuple[list, list[float]]] = {}
    for events in sorted(pathlib.Path(log_dir).glob("events.out.tfevents.*")):
        acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
        acc.Reload()
        for tag in acc.Tags()["scalars"]:
            steps, values = out.setdefault(tag, ([], []))
            for e in acc.Scalars(tag):
                steps.append((e.step, e.wall_time) if wall else e.step)
                values.append(e.value)
    return out


def training_time(points) -> list:
    """Seconds of training at each logged (iteration, wall time) point: the wall clock, less the
    time between a run's last iteration and the first of a run resumed from it (logs of both in one
    folder), which is a pause, not training: such a gap counts as one median iteration."""
    walls = [w for _, w in points]
    if not walls:
        return []
    steps = sorted(b - a for a, b in zip(walls, walls[1:], strict=False))
    typical = steps[len(steps) // 2] if steps else 0.0
    out, t = [0.0], 0.0
    for a, b in zip(walls, walls[1:], strict=False):
        gap = b - a
        t += typical if gap > 20 * typical + 10 else gap
        out.append(t)
    return out


def progress(log_dir, out_png, steps_per_iteration: int, control_dt: float = 0.02) -> bool:
    """Mean episode length (s, with exploration noise) against env-steps and against wall time."""
    s = scalars(log_dir, wall=True)
    if "Train/mean_episode_length" not in s:
        return False
    x, y = s["Train/mean_episode_length"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    axes[0].plot([i * steps_per_iteration / 1e6 for i, _ in x], [v * control_dt for v in y], color="tab:green")
    axes[0].set_xlabel("env-steps (millions)")
    axes[1].plot([m / 60 for m in training_time(x)], [v * control_dt for v in y], color="tab:green")
    axes[1].set_xlabel("wall time (minutes)")
    for ax in axes:
        ax.set_ylabel("mean episode length (s)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return True


def plot(log_dir, out_png, control_dt: float = 0.02) -> bool:
    """Writes the curves; False when `log_dir` has no training logs."""
    s = scalars(log_dir)
    if "Train/mean_reward" not in s:
        return False
    terms = sorted(t for t in s if t.startswith("Episode_Reward/"))
    panels = [("Train/mean_reward", "mean episode return", 1.0), ("Train/mean_episode_length", "mean episode length (s)", control_dt)]
    panels += [(t, f"{t.split('/', 1)[1]} (mean per step, unweighted)", 1.0) for t in terms]
    panels.append(("Policy/mean_std", "policy action std", 1.0))
    panels = [p for p in panels if p[0] in s]
    cols = 4
    rows = -(-len(panels) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.2 * rows), squeeze=False)
    axes = axes.ravel()
    for ax, (tag, title, scale) in zip(axes, panels, strict=False):  # more axes than panels: the rest are blank
        x, y = s[tag]
        ax.plot(x, [v * scale for v in y], color="tab:green" if "length" in tag else "tab:blue")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("iteration")
    for ax in axes[len(panels) :]:
        ax.axis("off")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_png, dpi=90)
    plt.close(fig)
    return True


def main() -> None:
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    out = sys.argv[2] if len(sys.argv) == 3 else str(pathlib.Path(sys.argv[1]) / "curves.png")
    if not plot(sys.argv[1], out):
        sys.exit(f"{sys.argv[1]}: no rsl-rl TensorBoard logs")
    print(out)


if __name__ == "__main__":
    main()
