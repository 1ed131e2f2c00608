"""Is the retargeted reference physically trackable, and does sigma separate good from poor tracking?

Usage: kinecorr-reference-check (python -m kinecorr_training.reference_check) [--envs 16] [--variant 'TOML' ...] [--sigmas 0.5 1 2 4] [--endpoint E]

Plays the reference's joint targets with a zero residual (`action_offset = "reference"`) from
`--envs` evenly spaced phases (`reset_phase = "spread"`), once as shipped and once per
`--variant` (task overrides, e.g. '[physics]\\ntorque_limit_scale = 4.0'). For each it prints the
seconds walked, the falls by cause, how many fell forward or backward (the torso's up axis at the
last state before the fall) and how far the base sank under the reference's by mid-episode. Then
the reward exp(-d_C / sigma) per `--sigmas` value at the reference itself, 0.2 s into the
zero-residual play and at the last state before a fall (docs/training.md).
"""

import argparse

import numpy as np

from kinecorr_client import protocol
from kinecorr_client.envs import RemoteVecEnv

BASE = 'action_offset = "reference"\nreset_phase = "spread"\n'


def up_xy(quat: np.ndarray) -> np.ndarray:
    """World x (forward) and y of the body's z axis, from (qx, qy, qz, qw) rows."""
    x, y, z, w = quat.T
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x)], 1)


def play(envs: int, overrides: str, endpoint=None, seconds: float = 20.0) -> dict:
    v = RemoteVecEnv(num_envs=envs, endpoint=endpoint, seed=1000, task_overrides=BASE + overrides)
    try:
        zeros = np.zeros((envs, v.single_action_space.shape[0]), np.float32)
        alive, walked = np.ones(envs, bool), np.zeros(envs)
        cause, up_at_fall, d_fall = np.zeros(envs, int), np.zeros((envs, 2)), np.full(envs, np.nan)
        prev = v.inspect()
        d_start, d_02, sink = prev["d_c"].copy(), None, []
        for k in range(round(seconds / v.control_dt)):
            _, _, term, trunc, info = v.step(zeros)
            walked[alive] += v.control_dt  # as kinecorr-play counts: the step that ends an episode is walked
            done = alive & (term | trunc)
            fell = done & term
            cause[fell] = info["termination"][fell]
            up_at_fall[fell], d_fall[fell] = up_xy(prev["base"][fell, 3:]), prev["d_c"][fell]
            alive &= ~done
            prev = v.inspect()
            if k == round(0.2 / v.control_dt) - 1:
                d_02 = prev["d_c"].copy()
            if alive.any():
                sink.append(float((prev["reference_base"][alive, 2] - prev["base"][alive, 2]).mean()))
            if not alive.any():
                break
        return {
            "walked": walked,
            "cause": cause,
            "forward": int((up_at_fall[:, 0] > np.abs(up_at_fall[:, 1])).sum()),
            "backward": int((-up_at_fall[:, 0] > np.abs(up_at_fall[:, 1])).sum()),
            "sink_mid_m": sink[len(sink) // 2] if sink else float("nan"),
            "d_start": d_start,
            "d_02": d_02,
            "d_fall": d_fall,
        }
    finally:
        v.close()


def main() -> None:
    ap = argparse.ArgumentParser(prog="kinecorr-reference-check", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--variant", action="append", default=[], help="task overrides (TOML) of one more row")
    ap.add_argument("--sigmas", type=float, nargs="+", default=[0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--endpoint")
    args = ap.parse_args()
    print("| variant | seconds walked, mean (median) | falls: height / tilt | forward / backward | base below the reference at mid-episode |")
    print("|---|---|---|---|---|")
    shipped = None
    for overrides in ["", *args.variant]:
        r = play(args.envs, overrides, args.endpoint)
        shipped = shipped or r
        counts = np.bincount(r["cause"], minlength=len(protocol.TERMINATIONS))
        name = overrides.replace("\n", "; ") or "as shipped"
        print(
            f"| `{name}` | {r['walked'].mean():.2f} ({np.median(r['walked']):.2f}) | {counts[1]} / {counts[2]} | {r['forward']} / {r['backward']} | {100 * r['sink_mid_m']:.1f} cm |"
        )
    d = {"reference": shipped["d_start"], "0.2 s in": shipped["d_02"], "at a fall": shipped["d_fall"][np.isfinite(shipped["d_fall"])]}
    print("\nd_C (m): " + ", ".join(f"{k} {v.mean():.2f}" for k, v in d.items() if v is not None and len(v)))
    print("\n| sigma (m) | " + " | ".join(k for k in d) + " | reference / fall |")
    print("|---|" + "---|" * (len(d) + 1))
    for s in args.sigmas:
        r = {k: float(np.exp(-v / s).mean()) if v is not None and len(v) else float("nan") for k, v in d.items()}
        print(f"| {s:g} | " + " | ".join(f"{x:.3f}" for x in r.values()) + f" | {r['reference'] / r['at a fall']:.3g} |")


if __name__ == "__main__":
    main()
