"""Tabulates bench/teleop/run.sh's reports (markdown), RMP next to the IK anchor of the same run."""

import json
import pathlib
import sys

out = pathlib.Path(sys.argv[1])
rows = []
print(
    "| motion | follower | cycle median (us) | cycle p99 (us) | overruns | d_C mean (m) | tool error mean / max (cm) | joint margin min (rad) | speed margin min | obstacle min (cm) | self min (cm) |"
)
print("|---|---|---|---|---|---|---|---|---|---|---|")
# Distances: the URDF's collision shapes (parry), negative inside; the RMPs' spheres in brackets.
p99 = {}
for motion in ["reach", "circle", "pick_place", "overreach"]:
    for follower in ["rmp", "ik"]:
        r = json.loads((out / f"{motion}-{follower}.json").read_text())
        t = r["tracking"]
        p99[(motion, follower)] = r["cycle_us_p99"]

        def cm(urdf, spheres):
            return "-" if urdf is None or urdf > 1e3 else f"{100 * urdf:.1f} ({100 * spheres:.1f})"

        obstacle = cm(r["urdf_obstacle_distance_min"], t["obstacle_distance_min"])
        own = cm(r["urdf_self_distance_min"], t["self_distance_min"])
        label = motion + (" (unreachable, scale 5)" if motion == "overreach" else "")
        print(
            f"| {label} | {follower} | {r['cycle_us_median']:.0f} | {r['cycle_us_p99']:.0f} | {r['overruns']} of {r['cycles']} | {t['d_c_mean']:.3f} | "
            f"{100 * t['tool_error_mean']:.1f} / {100 * t['tool_error_max']:.1f} | {t['joint_margin_min']:.2f} | {t['speed_margin_min']:.2f} | {obstacle} | {own} |"
        )
worst = max(v for (m, f), v in p99.items() if f == "rmp")
ik = max(v for (m, f), v in p99.items() if f == "ik")
nodes = json.loads((out / "reach-rmp.json").read_text())["rmp_nodes"]
print(
    f"\nRMP follower ({nodes} RMP tree nodes, every RMP active): worst p99 {worst:.0f} us per cycle "
    f"({'meets' if worst <= 1000 else 'misses'} the 1 kHz target: p99 <= 1000 us); the IK anchor's worst p99 {ik:.0f} us "
    f"(RMP / IK = {worst / ik:.1f}x). The paper's demo: about 100 Hz (10,000 us per cycle)."
)
