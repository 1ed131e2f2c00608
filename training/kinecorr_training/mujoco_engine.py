"""MuJoCo as a second engine for a robot served by Kinecorr (sim-to-sim): the robot built from its
URDF with a free base, a floor that only the task's ground-contact links touch (as the task's
rapier world has it), and one position actuator per joint of the deployment contract, in its
order, with its gains and effort limits (MuJoCo's own PD, targets clamped to the joint range
as the task clamps them). States are read and written in the server's terms: base pose x, y, z,
qx, qy, qz, qw and velocity (linear, angular) in the world frame, joints in the contract's order.

`bench/sim` builds its MuJoCo H1 here too, so the fidelity marks and the sim-to-sim play step the
same model.
"""

import tempfile
import xml.etree.ElementTree as ET

import mujoco
import numpy as np


def _root_link(urdf: ET.Element) -> ET.Element:
    children = {j.find("child").get("link") for j in urdf.findall("joint")}
    return next(link for link in urdf.findall("link") if link.get("name") not in children)


# MuJoCo's integrator for the sim-to-sim play: the task's PD is an implicit spring-damper (the
# contract's `pd.model` "spring"), and MuJoCo integrates an actuator's damping implicitly only
# with its implicit integrators; `implicitfast` is the one MuJoCo recommends for new models (its
# changelog since 2.3.3; mjlab's built-in actuators rely on it). `bench/sim` keeps "Euler", the
# default of the H1 model it measures against.
INTEGRATOR = "implicitfast"


def build(urdf_path, kp, kd, effort, joints, dt=0.002, ground_contact=(), fixed_base=False, base_height=1.0, integrator=INTEGRATOR) -> mujoco.MjModel:
    """The MuJoCo model of `urdf_path` with actuators for `joints` (names, the contract's order)
    at gains `kp`, `kd` and force limits `effort` (one per joint), MuJoCo step `dt` and
    `integrator`. Only bodies whose name contains one of `ground_contact` touch the floor (all
    when empty); the robot does not collide with itself. `fixed_base` welds the root
    `base_height` m up (step responses)."""
    m = mujoco.MjModel.from_xml_string(open(urdf_path).read())
    with tempfile.NamedTemporaryFile(suffix=".xml") as f:
        mujoco.mj_saveLastXML(f.name, m)
        root = ET.parse(f.name).getroot()
    world = root.find("worldbody")
    urdf = ET.parse(urdf_path).getroot()
    link = _root_link(urdf)
    base = ET.Element("body", name=link.get("name"), pos=f"0 0 {base_height}")
    if not fixed_base:
        ET.SubElement(base, "freejoint", name="root")
    # The root link's inertial, from the URDF (MuJoCo merged it into the world).
    inertial = link.find("inertial")
    if inertial is not None:
        i = inertial.find("inertia").attrib
        origin = inertial.find("origin")
        ET.SubElement(
            base,
            "inertial",
            pos=origin.get("xyz", "0 0 0") if origin is not None else "0 0 0",
            mass=inertial.find("mass").get("value"),
            fullinertia=" ".join(i[k] for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")),
        )
    for child in list(world):
        world.remove(child)
        base.append(child)
    world.append(base)
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 1", contype="0", conaffinity="1", friction="1 0.005 0.0001")
    for g in base.iter("geom"):
        g.set("contype", "1")
        g.set("conaffinity", "0")
    if ground_contact:
        for body in base.iter("body"):
            if not any(p in body.get("name", "") for p in ground_contact):
                for g in body.findall("geom"):
                    g.set("contype", "0")
    by_name = {j.get("name"): j for j in base.iter("joint")}
    missing = [n for n in joints if n not in by_name]
    if missing:
        raise ValueError(f"{urdf_path}: no joint {missing} (the contract's joint order names them); its joints: {sorted(by_name)}")
    act = ET.SubElement(root, "actuator")
    for name, p, d, e in zip(joints, kp, kd, effort, strict=True):
        ET.SubElement(
            act,
            "position",
            joint=name,
            kp=repr(float(p)),
            kv=repr(float(d)),
            forcerange=f"{-float(e)!r} {float(e)!r}",
            forcelimited="true",
            ctrlrange=by_name[name].get("range", "-1e9 1e9"),
            ctrllimited="true",
        )
    opt = root.find("option")
    if opt is None:
        opt = ET.SubElement(root, "option")
    opt.set("timestep", repr(float(dt)))
    opt.set("integrator", integrator)
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


class Robot:
    """One robot in its own MuJoCo data, read and written in the server's terms (module doc)."""

    def __init__(self, model: mujoco.MjModel, joints):
        self.model, self.data = model, mujoco.MjData(model)
        self.qpos = np.array([model.joint(n).qposadr[0] for n in joints])
        self.qvel = np.array([model.joint(n).dofadr[0] for n in joints])
        # Actuators were made in contract order.
        assert model.nu == len(joints)

    def _base_rotation(self) -> np.ndarray:
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, self.data.qpos[3:7])
        return rot.reshape(3, 3)

    def set_state(self, base, base_velocity, q, qd) -> None:
        d = self.data
        mujoco.mj_resetData(self.model, d)
        x, y, z, qx, qy, qz, qw = base
        d.qpos[:7] = [x, y, z, qw, qx, qy, qz]
        d.qpos[self.qpos] = q
        # MuJoCo's free joint: linear velocity in the world frame, angular in the body's.
        d.qvel[:3] = base_velocity[:3]
        d.qvel[3:6] = self._base_rotation().T @ np.asarray(base_velocity[3:6])
        d.qvel[self.qvel] = qd
        d.ctrl[:] = q
        mujoco.mj_forward(self.model, d)

    def state(self):
        """(base x, y, z, qx, qy, qz, qw; base velocity linear, angular in the world; q; qd)."""
        d = self.data
        w, qx, qy, qz = d.qpos[3:7]
        angular = self._base_rotation() @ d.qvel[3:6]
        base = np.array([*d.qpos[:3], qx, qy, qz, w])
        return base, np.concatenate([d.qvel[:3], angular]), d.qpos[self.qpos].copy(), d.qvel[self.qvel].copy()

    def step(self, targets, substeps: int) -> None:
        self.data.ctrl[:] = targets
        mujoco.mj_step(self.model, self.data, nstep=substeps)
