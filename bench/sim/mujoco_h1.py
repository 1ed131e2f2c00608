"""MuJoCo stepping the project's H1 (configs/robots/h1.urdf with a free joint added) with the same
PD law and 50 Hz control as the Kinecorr task; prints env-steps per second as JSON.

MuJoCo imports the URDF with the pelvis welded to the world; this script wraps the pelvis and
its subtree in a body with a free joint, adds a floor (robot geoms collide with the floor only,
as in Kinecorr, and only those of the task's `ground_contact` links when it names some) and
position actuators with the task's kp, kd and the URDF effort limits (PD inside MuJoCo, which
favours MuJoCo over a Python PD). Falls (pelvis below 0.6 m) reset to standing.

Usage: mujoco_h1.py URDF TASK_TOML --dt 0.002 --substeps 10 [--seconds 3]
       mujoco_h1.py URDF TASK_TOML --dt 0.002 --substeps 10 --fidelity TRAJECTORY.json
The second form prints the fidelity marks `bench-sim fidelity` prints for rapier (fidelity.py
compares them): standing 20 s at the standing pose, and the trajectory's PD targets replayed open
loop from its first frame at rest.
"""

import argparse
import json
import time
import tomllib
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

STANDING = {"hip_pitch": -0.4, "knee": 0.8, "ankle": -0.4}


def build(urdf_path, gains, dt, ground_contact=(), fixed_base=False):
    m = mujoco.MjModel.from_xml_string(open(urdf_path).read())
    mujoco.mj_saveLastXML("/tmp/kinecorr_h1_mj.xml", m)
    root = ET.parse("/tmp/kinecorr_h1_mj.xml").getroot()
    world = root.find("worldbody")
    pelvis = ET.Element("body", name="pelvis", pos="0 0 2.0" if fixed_base else "0 0 0.975")
    if not fixed_base:
        ET.SubElement(pelvis, "freejoint", name="root")
    # The pelvis link's inertial, from the URDF (MuJoCo merged it into the world).
    urdf = ET.parse(urdf_path).getroot()
    link = next(e for e in urdf.findall("link") if e.get("name") == "pelvis")
    inertial = link.find("inertial")
    i = inertial.find("inertia").attrib
    ET.SubElement(
        pelvis,
        "inertial",
        pos=inertial.find("origin").get("xyz"),
        mass=inertial.find("mass").get("value"),
        fullinertia=" ".join(i[k] for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")),
    )
    for child in list(world):
        world.remove(child)
        pelvis.append(child)
    world.append(pelvis)
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 1", contype="0", conaffinity="1", friction="1 0.005 0.0001")
    for g in pelvis.iter("geom"):
        g.set("contype", "1")
        g.set("conaffinity", "0")
    # The task's [physics] ground_contact: only bodies whose name matches touch the floor.
    if ground_contact:
        for body in pelvis.iter("body"):
            if not any(p in body.get("name", "") for p in ground_contact):
                for g in body.findall("geom"):
                    g.set("contype", "0")
    act = ET.SubElement(root, "actuator")
    for j in pelvis.iter("joint"):
        name = j.get("name")
        pattern = max((p for p in gains if p in name), key=len)
        lo, hi = j.get("actuatorfrcrange", "-1000 1000").split()
        ET.SubElement(
            act,
            "position",
            joint=name,
            kp=str(gains[pattern]["kp"]),
            kv=str(gains[pattern]["kd"]),
            forcerange=f"{lo} {hi}",
            forcelimited="true",
            ctrlrange=j.get("range"),
            ctrllimited="true",
        )
    opt = root.find("option")
    if opt is None:
        opt = ET.SubElement(root, "option")
    opt.set("timestep", str(dt))
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    return model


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
