"""Compares rapier's fidelity marks with MuJoCo's (both JSON, from `bench-sim fidelity` and
`mujoco_h1.py --fidelity`) against the marks of docs/benchmarks.md: standing 20 s with pelvis
height within 2 cm and drift within 5 cm of MuJoCo's; per-joint RMS position difference at most
0.05 rad over the first 0.5 s of the open-loop replay; time to fall within 25% of MuJoCo's.

Standing at the task's gains: H1 falls in both engines (the soft RL gains do not hold it up
unaided), so the standing mark compares the time it stands and its pelvis height after 1 s.

Usage: fidelity.py RAPIER.json MUJOCO.json  (prints one line of figures, then PASS or FAIL)
"""

import json
import sys

import numpy as np

DT = 0.02  # control step of both series


def rise(s):
    """Seconds to 90% of the step."""
    step = s["target"] - s["start"]
    return next(((k + 1) * DT for k, q in enumerate(s["q"]) if (q - s["start"]) >= 0.9 * step), float("inf"))


def overshoot(s):
    """Largest excess past the target, as a fraction of the step."""
    step = s["target"] - s["start"]
    return max(0.0, (max(s["q"]) - s["target"]) / step)


def steady(s):
    """Mean distance to the target over the last 0.2 s."""
    return float(np.mean([abs(q - s["target"]) for q in s["q"][-10:]]))


def main():
    r, m = (json.load(open(p)) for p in sys.argv[1:3])
    assert r["joint_names"] == m["joint_names"]
    dq = np.array(r["replay_q"]) - np.array(m["replay_q"])
    n = min(len(r["replay_q"]), len(m["replay_q"]))
    rms_q = np.sqrt((dq[:n] ** 2).mean(axis=0)) if n else np.full(len(r["joint_names"]), np.inf)
    dtau = np.array(r["replay_tau"][:n]) - np.array(m["replay_tau"][:n])
    rms_tau = np.sqrt((dtau**2).mean(axis=0))

    def fall(x):
        return x["time_to_fall"] if x["time_to_fall"] is not None else x["replay_seconds"]

    # Standing: when MuJoCo stands the 20 s, height and drift within 2 and 5 cm of its; when it
    # falls (the task's soft gains do not hold H1 up unaided), the pelvis height after 1 s within
    # 2 cm and the standing time within 25% of its.
    if m["stand_fall"] is None:
        stand_ok = r["stand_fall"] is None and abs(r["stand_height"] - m["stand_height"]) <= 0.02 and abs(r["stand_drift"] - m["stand_drift"]) <= 0.05
    else:
        stand_ok = (
            r["stand_fall"] is not None and abs(r["stand_height_1s"] - m["stand_height_1s"]) <= 0.02 and abs(r["stand_fall"] / m["stand_fall"] - 1) <= 0.25
        )
    fall_ratio = fall(r) / fall(m)
    worst = int(np.argmax(rms_q))
    ok = stand_ok and rms_q.max() <= 0.05 and abs(fall_ratio - 1) <= 0.25
    print(
        json.dumps(
            {
                "rapier": f"{r['pd']} dt {r['dt']} x {r['substeps']} substeps",
                "mujoco": f"{m['engine']} dt {m['dt']} x {m['substeps']}",
                "stand_fall_s": [r["stand_fall"], m["stand_fall"]],
                "stand_height_1s_m": [round(r["stand_height_1s"], 4), round(m["stand_height_1s"], 4)],
                "stand_height_20s_m": [round(r["stand_height"], 4), round(m["stand_height"], 4)],
                "stand_drift_m": [round(r["stand_drift"], 4), round(m["stand_drift"], 4)],
                "replay_rms_q_rad_max": round(float(rms_q.max()), 4),
                "replay_rms_q_worst_joint": r["joint_names"][worst],
                "replay_rms_q_rad_mean": round(float(rms_q.mean()), 4),
                "replay_rms_tau_nm_mean": round(float(rms_tau.mean()), 2),
                "replay_rms_tau_nm_max": round(float(rms_tau.max()), 2),
                "time_to_fall_s": [fall(r), fall(m)],
                "time_to_fall_ratio": round(fall_ratio, 3),
            }
        )
    )
    # Fixed-base step responses per joint group (reported; the issue sets no mark on them).
    for group, a in r["steps"].items():
        b = m["steps"][group]
        print(
            json.dumps(
                {
                    "step": group,
                    "joint": a["joint"],
                    **{
                        k: [round(x, 3) for x in v]
                        for k, v in (("rise_s", (rise(a), rise(b))), ("overshoot", (overshoot(a), overshoot(b))), ("steady_error_rad", (steady(a), steady(b))))
                    },
                }
            )
        )
    print("PASS" if ok else "FAIL")


if __name__ == "__main__":
    main()
