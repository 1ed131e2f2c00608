"""MuJoCo stepping the project's H1 (configs/robots/h1.urdf with a free joint added) with the same
PD law and 50 Hz control as the Kinecorr task; prints env-steps per second as JSON.

The model is the sim-to-sim play's (`kinecorr_training.mujoco_engine.build`): the pelvis and its
subtree in a body with a free joint, a floor (robot geoms collide with the floor only, as in
Kinecorr, and only those of the task's `ground_contact` links when it names some) and position
actuators with the task's kp, kd and the URDF effort limits (PD inside MuJoCo, which favours
MuJoCo over a Python PD). Falls (pelvis below 0.6 m) reset to standing.

Usage: mujoco_h1.py URDF TASK_TOML --dt 0.002 --substeps 10 [--seconds 3]
       mujoco_h1.py URDF TASK_TOML --dt 0.002 --substeps 10 --fidelity TRAJECTORY.json
The second form prints the fidelity marks `bench-sim fidelity` prints for rapier (fidelity.py
compares them): standing 20 s at the standing pose, and the trajectory's PD targets replayed open
loop from its first frame at rest.
"""

import argparse
import json
import pathlib
import sys
import time
import tomllib
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

# The MuJoCo model users import for the sim-to-sim play (training/kinecorr_training/mujoco_engine.py).
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "training"))
from kinecorr_training import mujoco_engine  # noqa: E402

STANDING = {"hip_pitch": -0.4, "knee": 0.8, "ankle": -0.4}


def build(urdf_path, gains, dt, ground_contact=(), fixed_base=False):
    """The H1 of `urdf_path` as `kinecorr_training.mujoco_engine` builds it for the sim-to-sim
    play, with the task's gains by joint-name pattern and the URDF's effort limits, actuators in
    MuJoCo's joint order."""
    plain = mujoco.MjModel.from_xml_string(open(urdf_path).read())
    joints = [plain.joint(k).name for k in range(plain.njnt)]
    limits = {j.get("name"): j.find("limit") for j in ET.parse(urdf_path).getroot().findall("joint")}
    gain = [gains[max((p for p in gains if p in n), key=len)] for n in joints]
    return mujoco_engine.build(
        urdf_path,
        [g["kp"] for g in gain],
        [g["kd"] for g in gain],
        [float(limits[n].get("effort")) for n in joints],
        joints,
        dt=dt,
        ground_contact=ground_contact,
        fixed_base=fixed_base,
        base_height=2.0 if fixed_base else 0.975,
        integrator="Euler",  # the H1 model's own default, which this benchmark's anchor runs
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("urdf")
    ap.add_argument("task")
    ap.add_argument("--dt", type=float, default=0.002)
    ap.add_argument("--substeps", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--fidelity")
    args = ap.parse_args()
    cfg = tomllib.load(open(args.task, "rb"))
    gains = cfg["physics"]["gains"]
    scale = cfg.get("action_scale", 0.25)
    m = build(args.urdf, gains, args.dt, cfg["physics"].get("ground_contact", ()))
    d = mujoco.MjData(m)
    names = [m.joint(k).name for k in range(1, m.njnt)]
    standing = np.array([next((v for p, v in STANDING.items() if p in n), 0.0) for n in names])

    def reset():
        mujoco.mj_resetData(m, d)
        d.qpos[2] = 0.975
        d.qpos[7:] = standing
        d.ctrl[:] = standing

    if args.fidelity:
        fixed = build(args.urdf, gains, args.dt, cfg["physics"].get("ground_contact", ()), fixed_base=True)
        return fidelity(m, d, names, standing, args, fixed)
    reset()
    k, steps, resets = 0, 0, 0
    start = time.perf_counter()
    while time.perf_counter() - start < args.seconds:
        action = np.sin((k * m.nu + np.arange(m.nu)) * 0.618) * 0.3
        d.ctrl[:] = standing + scale * action
        mujoco.mj_step(m, d, nstep=args.substeps)
        if d.qpos[2] < 0.6:
            reset()
            resets += 1
        k += 1
        steps += 1
    rate = steps / (time.perf_counter() - start)
    print(
        json.dumps({"env_steps_per_s": rate, "dt": args.dt, "substeps": args.substeps, "resets": resets, "nq": m.nq, "nu": m.nu, "mujoco": mujoco.__version__})
    )


STEP_GROUPS = ("hip_pitch", "knee", "ankle", "torso", "shoulder_pitch", "elbow")


def step_responses(fm, standing, args):
    """Fixed base 2 m up, standing targets, then +0.3 rad on one group's joints: its left joint over 1 s."""
    fd = mujoco.MjData(fm)
    names = [fm.joint(k).name for k in range(fm.njnt)]
    out = {}
    for group in STEP_GROUPS:
        mujoco.mj_resetData(fm, fd)
        fd.qpos[:] = standing
        target = standing.copy()
        for k, n in enumerate(names):
            if group in n:
                target[k] += 0.3
        joint = next((k for k, n in enumerate(names) if n.startswith("left_") and group in n), next(k for k, n in enumerate(names) if group in n))
        series = []
        for _ in range(50):
            fd.ctrl[:] = target
            mujoco.mj_step(fm, fd, nstep=args.substeps)
            series.append(float(fd.qpos[joint]))
        out[group] = {"joint": names[joint], "start": float(standing[joint]), "target": float(target[joint]), "q": series}
    return out


def fidelity(m, d, names, standing, args, fixed):
    traj = json.load(open(args.fidelity))
    order = [names.index(n) for n in traj["joint_names"]]  # trajectory joint -> MuJoCo joint index
    mujoco.mj_resetData(m, d)
    d.qpos[2] = 0.975
    d.qpos[7:] = standing
    mujoco.mj_forward(m, d)
    start = d.qpos[:3].copy()
    heights = []
    for _ in range(1000):
        d.ctrl[:] = standing
        mujoco.mj_step(m, d, nstep=args.substeps)
        heights.append(float(d.qpos[2]))
    end = d.qpos[:3].copy()
    mujoco.mj_resetData(m, d)
    d.qpos[:3] = traj["base_position"][0]
    d.qpos[3:7] = traj["base_orientation"][0]
    for i, j in enumerate(order):
        d.qpos[7 + j] = traj["joint_positions"][0][i]
    mujoco.mj_forward(m, d)
    q, tau, fall = [], [], None
    frames = len(traj["joint_positions"])
    for k in range(1, 501):
        target = traj["joint_positions"][min(k, frames - 1)]
        for i, j in enumerate(order):
            d.ctrl[j] = target[i]
        mujoco.mj_step(m, d, nstep=args.substeps)
        if k <= 25:
            q.append([float(d.qpos[7 + j]) for j in order])
            tau.append([float(d.actuator_force[j]) for j in order])
        if d.qpos[2] < 0.6:
            fall = k * args.dt * args.substeps
            break
    print(
        json.dumps(
            {
                "steps": step_responses(fixed, standing, args),
                "engine": f"mujoco {mujoco.__version__}",
                "dt": args.dt,
                "substeps": args.substeps,
                "joint_names": traj["joint_names"],
                "stand_height": float(end[2]),
                "stand_min_height": min(heights),
                "stand_drift": float(np.linalg.norm((end - start)[:2])),
                "stand_height_1s": heights[49],
                "stand_fall": next(((k + 1) * args.dt * args.substeps for k, h in enumerate(heights) if h < 0.6), None),
                "replay_q": q,
                "replay_tau": tau,
                "time_to_fall": fall,
                "replay_seconds": 500 * args.dt * args.substeps,
            }
        )
    )


if __name__ == "__main__":
    main()
