"""Pictures of a `kinecorr teleop --report` run: both arms side by side with X* between them
(GIF), and d_C, the tool error, clearance (the URDF's shapes) and the joint-limit and speed
margins over time (PNG).

Usage: draw_teleop.py REPORT.json OUT_DIR
"""

import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402


def plot(r: dict, out: pathlib.Path) -> None:
    t = np.arange(len(r["trace"]["d_c"])) / r["rate_hz"]
    tr = r["trace"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    axes[0, 0].plot(t, tr["d_c"], color="tab:blue")
    axes[0, 0].set_title("d_C (m)")
    axes[0, 1].plot(t, 100 * np.array(tr["tool_error"]), color="tab:orange")
    axes[0, 1].set_title("tool error (cm)")
    axes[1, 0].plot(t, 100 * np.array(r["urdf_obstacle_distance"]), label="to the obstacle")
    axes[1, 0].plot(t, 100 * np.array(r["urdf_self_distance"]), label="between links")
    axes[1, 0].axhline(0, color="black", lw=0.8)
    axes[1, 0].set_title("clearance, URDF shapes (cm)")
    axes[1, 0].legend(fontsize=8)
    axes[1, 1].plot(t, tr["joint_margin"], label="position (rad)")
    axes[1, 1].plot(t, tr["speed_margin"], label="speed (fraction of limit)")
    axes[1, 1].axhline(0, color="black", lw=0.8)
    axes[1, 1].set_title("smallest joint-limit margins")
    axes[1, 1].legend(fontsize=8)
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"kinecorr teleop: {r['leader']}, follower {r['follower']}")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def gif(r: dict, out: pathlib.Path) -> None:
    f = r["frames"]
    # The leader's own (scaled) shape: its placed nodes less the home anchor.
    lead, foll = np.array(f["leader"]) - np.array(f["leader_anchor"]), np.array(f["follower"])
    # Side by side: the follower at its place, the leader shifted along -y by 1.2 m, X* in yellow.
    shift = np.array([0.0, -1.2, 0.0])
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")

    def draw(k):
        ax.clear()
        for a, b in f["follower_edges"]:
            ax.plot(*zip(foll[k, a], foll[k, b], strict=True), color="dimgray", lw=3)
        for a, b in f["leader_edges"]:
            ax.plot(*zip(lead[k, a] + shift, lead[k, b] + shift, strict=True), color="tab:blue", lw=3)
        for i, j in f["pairs"]:
            ax.plot(*zip(lead[k, i] + shift, foll[k, j], strict=True), color="gold", lw=0.8)
        for o in f["obstacles"]:
            if o["shape"] == "sphere":
                c, rad = np.array(o["center"]), o["radius"]
                u, v = np.mgrid[0 : 2 * np.pi : 12j, 0 : np.pi : 8j]
                ax.plot_wireframe(c[0] + rad * np.cos(u) * np.sin(v), c[1] + rad * np.sin(u) * np.sin(v), c[2] + rad * np.cos(v), color="tab:red", lw=0.5)
        ax.set_xlim(-0.4, 1.4)
        ax.set_ylim(-1.6, 0.8)
        ax.set_zlim(0, 1.4)
        ax.set_box_aspect((1.8, 2.4, 1.4))
        ax.view_init(elev=18, azim=-60)
        ax.set_title(f"t = {k / f['rate_hz']:.2f} s   blue: Panda leader (scaled, shifted 1.2 m)   grey: UR10e follower   yellow: X*", fontsize=7)

    anim = FuncAnimation(fig, draw, frames=len(foll), interval=1000 / f["rate_hz"])
    anim.save(out, writer=PillowWriter(fps=f["rate_hz"]))
    plt.close(fig)


def main() -> None:
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    r = json.loads(pathlib.Path(sys.argv[1]).read_text())
    out = pathlib.Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    plot(r, out / "teleop.png")
    gif(r, out / "teleop.gif")
    print(f"wrote {out / 'teleop.png'}, {out / 'teleop.gif'}")


if __name__ == "__main__":
    main()
