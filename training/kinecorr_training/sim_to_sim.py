"""The pinned evaluation with MuJoCo as the engine (`kinecorr-play --engine mujoco`): the policy
trained in rapier drives the robot in MuJoCo under the deployment contract's PD and rates, while
the server computes each MuJoCo state's observation, reward and fall with the task's own code
(an `Evaluate` request per control step), so nothing of the task is written twice.

Each control step: MuJoCo's state goes to the server, which returns the observation and the
next step's action offset; the policy's mean action `a` asks for `offset + action_scale * a`,
and MuJoCo steps `control_dt / mujoco_dt` times. Env k starts where the rapier evaluation's env
k starts (the server's own reset state, noise included), so the two engines are compared start
for start; for the first `compare_s` seconds the policy also drives the rapier env in lockstep,
and the joints' closed-loop divergence between the two engines is reported (which joint leaves
first, and by how much each does).
"""

import json
import pathlib
import tomllib

import numpy as np
import torch
from tensordict import TensorDict

from . import config, evaluate, mujoco_engine, runner, ship

# A joint has left the other engine's trajectory when the two differ by this much (rad).
DIVERGED_RAD = 0.1
# MuJoCo's step (s): its default, the step `bench/sim` measures fidelity at.
MUJOCO_DT = 0.002


def check_contract(given: dict, served: dict, source: str) -> None:
    """Refuses, naming the field, a contract that is not the served task's."""
    wrong = []
    for key in ("format", "joints", "control_dt", "physics_dt", "decimation"):
        if given.get(key) != served.get(key):
            wrong.append(f"{key}: {given.get(key)!r}, the served task has {served.get(key)!r}")
    for section, keys in (("pd", ("model", "kp", "kd", "effort_limit")), ("action", ("size", "offset", "scale")), ("observation", ("size",))):
        for key in keys:
            a, b = given.get(section, {}).get(key), served.get(section, {}).get(key)
            if a != b:
                wrong.append(f"{section}.{key}: {a!r}, the served task has {b!r}")
    if [t["name"] for t in given.get("observation", {}).get("terms", [])] != [t["name"] for t in served["observation"]["terms"]]:
        wrong.append("observation.terms: another layout than the served task's")
    if wrong:
        raise SystemExit(f"{source} is not the served task's contract:\n  " + "\n  ".join(wrong))


def ground_contact(c: dict) -> list:
    """The task's `[physics] ground_contact` link patterns (its TOML, then the session's
    overrides); none (every link touches the floor) for a robot whose task is derived."""
    path = config.task_config(c["env"])
    task = tomllib.loads(path.read_text()) if path else {}
    overrides = tomllib.loads(c["env"]["task_overrides"])
    return overrides.get("physics", {}).get("ground_contact", task.get("physics", {}).get("ground_contact", []))


def onnx_policy(path, contract: dict):
    """The deployed actor: the ONNX export (normaliser inside) run by onnxruntime on the
    contract's tensor names, observations (states x size) to mean actions, one observation per
    call as a robot runs it (the export takes a batch of one)."""
    import onnxruntime

    session = onnxruntime.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    names = contract["onnx"]

    def act(obs):
        rows = np.ascontiguousarray(obs, np.float32)
        return np.concatenate([session.run([names["output"]], {names["input"]: rows[k : k + 1]})[0] for k in range(len(rows))])

    return act


def checked(c: dict, contract, onnx):
    """The served task's contract, after `contract` (if given) is checked against it, and the
    deployed ONNX policy of `onnx` (None without), which needs `contract`'s tensor names."""
    served = ship.task_contract(c)
    if contract is not None:
        check_contract(contract, served, "the contract")
    if onnx is None:
        return served, None
    if contract is None or "onnx" not in contract:
        raise SystemExit(f"{onnx}: playing an ONNX policy needs its contract (the tensor names): contract.json beside it, or --contract")
    return served, onnx_policy(onnx, contract)


def evaluate_mujoco(
    checkpoint,
    c: dict,
    num_envs: int = 16,
    seconds=None,
    seed: int = 1000,
    endpoint=None,
    contract=None,
    compare_s: float = 2.0,
    integrator=mujoco_engine.INTEGRATOR,
    onnx=None,
) -> dict:
    """Plays `checkpoint` in MuJoCo with the pinned evaluation (module doc); `contract` (a
    contract.json's dict, e.g. the shipped policy's) is checked against the served task first.
    With `onnx` (the policy's ONNX export; needs `contract` for its tensor names) MuJoCo's robot
    is driven by it through onnxruntime, as a deployment would, and the checkpoint's actor only
    drives the rapier env it is compared with. Returns the metrics (as `evaluate.evaluate`'s,
    plus the divergence) and env 0's rollout."""
    contract, deployed = checked(c, contract, onnx)
    robot = config.path(c["env"].get("robot", "")) or config.ROOT / "configs/robots/h1.urdf"
    joints, pd = contract["joints"], contract["pd"]
    control_dt = contract["control_dt"]
    substeps = round(control_dt / MUJOCO_DT)
    model = mujoco_engine.build(robot, pd["kp"], pd["kd"], pd["effort_limit"], joints, dt=MUJOCO_DT, ground_contact=ground_contact(c), integrator=integrator)
    env = runner.make_env(evaluate.evaluation_config(c), num_envs=num_envs, seed=seed, endpoint=endpoint)
    try:
        vec = env.vec
        if vec.control_dt != control_dt or env.num_actions != len(joints):
            raise SystemExit(f"the session steps {env.num_actions} joints at {vec.control_dt} s, the contract {len(joints)} at {control_dt} s")
        rsl = runner.make_runner(env, c)
        runner.load_checkpoint(rsl, checkpoint)
        policy = rsl.get_inference_policy(device=c["runner"]["device"])

        def actor(obs):  # the checkpoint's actor on observation rows
            x = torch.as_tensor(obs)
            return policy(TensorDict({"policy": x, "critic": x}, batch_size=[len(x)])).numpy().astype(np.float32)

        scale = contract["action"]["scale"]
        horizon = env.max_episode_length if seconds is None else min(env.max_episode_length, round(seconds / control_dt))
        ins = vec.inspect()
        robots = [mujoco_engine.Robot(model, joints) for _ in range(num_envs)]
        for k, r in enumerate(robots):  # where the rapier evaluation's env k starts
            r.set_state(ins["base"][k], ins["base_velocity"][k], ins["q"][k], ins["qd"][k])
        tally = Episodes(ins, len(joints))
        lockstep = Lockstep(env, policy, min(horizon, round(compare_s / control_dt)))
        gap = None
        with torch.inference_mode():
            for t in range(horizon + 1):
                idx = np.flatnonzero(tally.alive)
                ev, bases = observe(vec, robots, idx, (tally.clip, tally.frame), (tally.last, tally.previous))
                tally.record(t, idx, ev, bases)
                lockstep.sample_mujoco(t, tally.alive, robots)
                if t == horizon or not tally.alive.any():
                    break
                keep = tally.alive[idx]  # the evaluated rows that still stand
                idx = idx[keep]
                obs = ev["observation"][keep]
                if deployed is None or t == 0:
                    action = actor(obs)
                if deployed is not None:
                    exported = deployed(obs).astype(np.float32)
                    if t == 0:  # the export is the checkpoint's actor: the two agree on the start states
                        gap = float(np.abs(exported - action).max())
                    action = exported
                targets = ev["offset"][keep] + scale * action
                for i, target in zip(idx, targets, strict=True):
                    robots[i].step(target, substeps)
                tally.acted(idx, action)
                lockstep.step(t)
        metrics = {
            "engine": f"mujoco {mujoco_engine.mujoco.__version__} ({integrator}, dt {MUJOCO_DT} x {substeps}, position actuators at the contract's gains)",
            "policy": "the ONNX export, onnxruntime" if deployed is not None else "the checkpoint's actor, torch",
            "checkpoint": str(checkpoint),
            "envs": num_envs,
            "seed": seed,
            "horizon_s": horizon * control_dt,
            **tally.metrics(control_dt),
            **({"onnx_vs_checkpoint_max_abs_action": gap} if deployed is not None else {}),
            "divergence": lockstep.divergence(joints, control_dt),
        }
        return {"metrics": metrics, "rollout": evaluate.with_graphs(tally.rollout, f"{robot.stem} in MuJoCo", control_dt, ins)}
    finally:
        env.close()


class Episodes:
    """What the evaluation keeps of each MuJoCo env's episode: where it is in its clip, its last
    two actions, whether it stands, and the sums `evaluate.episode_metrics` reads; env 0's nodes
    for the rollout. `ins`: the server's inspection of the start states."""

    def __init__(self, ins: dict, joints: int):
        n = len(ins["clip"])
        self.clip, self.frame = ins["clip"].astype(np.int64), ins["frame"].astype(np.int64)
        self.last, self.previous = np.zeros((n, joints), np.float32), np.zeros((n, joints), np.float32)
        self.alive = np.ones(n, bool)
        self.steps, self.reward, self.error, self.d_c = (np.zeros(n) for _ in range(4))
        self.cause, self.fall_phase = np.zeros(n, np.uint8), np.full(n, np.nan)
        self.start_base = ins["base"][:, :3].astype(np.float64).copy()
        self.end_base = self.start_base.copy()
        self.start_ref, self.end_ref = ins["reference_base"].copy(), ins["reference_base"].copy()
        self.rollout = None

    def record(self, t: int, idx, ev: dict, bases) -> None:
        """The server's evaluation `ev` of envs `idx` at control step `t` (0: the start states,
        which earn nothing); an env that fell stops."""
        if self.rollout is None:
            self.rollout = {"robot": [ev["robot_nodes"][0].tolist()], "reference": [ev["reference_nodes"][0].tolist()]}
        elif self.alive[0]:
            self.rollout["robot"].append(ev["robot_nodes"][0].tolist())
            self.rollout["reference"].append(ev["reference_nodes"][0].tolist())
        if t == 0:
            return
        self.reward[idx] += ev["reward"]
        self.error[idx] += ev["joint_error"]
        self.d_c[idx] += ev["d_c"]
        self.end_base[idx] = bases[:, :3]
        self.end_ref[idx] = ev["reference_base"]
        fell = ev["termination"] != 0
        self.cause[idx[fell]] = ev["termination"][fell]
        self.fall_phase[idx[fell]] = ev["phase"][fell]
        self.alive[idx[fell]] = False

    def acted(self, idx, action) -> None:
        """Envs `idx` took `action` and moved one frame on."""
        self.previous[idx], self.last[idx] = self.last[idx], action
        self.frame[idx] += 1
        self.steps[idx] += 1

    def metrics(self, control_dt: float) -> dict:
        walked = np.round(self.steps * control_dt, 6)
        measured = np.maximum(self.steps, 1)
        return evaluate.episode_metrics(
            walked,
            ~self.alive,
            (self.cause, self.fall_phase),
            (self.start_base, self.end_base, self.start_ref, self.end_ref),
            (self.error / measured, self.d_c / measured, self.reward / measured),
        )


class Lockstep:
    """The rapier env driven by the checkpoint's actor beside MuJoCo for the first `steps`
    control steps, both engines' joints sampled each step (NaN once an env has fallen), for the
    closed-loop divergence."""

    def __init__(self, env, policy, steps: int):
        self.env, self.policy, self.steps = env, policy, steps
        self.obs, self.alive = env.get_observations(), np.ones(env.num_envs, bool)
        self.q_rapier, self.q_mujoco = [], []

    def sample_mujoco(self, t: int, alive, robots) -> None:
        if t < self.steps:
            self.q_mujoco.append(np.where(alive[:, None], _joints(robots), np.nan))

    def step(self, t: int) -> None:
        """Samples the rapier joints, then steps rapier once."""
        if t < self.steps:
            self.q_rapier.append(np.where(self.alive[:, None], self.env.vec.inspect()["q"], np.nan))
            self.obs, _, dones, _ = self.env.step(self.policy(self.obs))
            self.alive &= ~dones.numpy().astype(bool)

    def divergence(self, joints, dt: float) -> dict:
        if len(self.q_rapier) < len(self.q_mujoco):
            self.q_rapier.append(np.where(self.alive[:, None], self.env.vec.inspect()["q"], np.nan))
        return divergence(np.array(self.q_rapier[: len(self.q_mujoco)]), np.array(self.q_mujoco), joints, dt)


def observe(vec, robots, idx, at, actions) -> tuple[dict, np.ndarray]:
    """The server's evaluation of the MuJoCo states of envs `idx` (`at`: every env's clip and
    frame; `actions`: every env's last and previous action), and their base poses."""
    (clip, frame), (last, previous) = at, actions
    states = [robots[i].state() for i in idx]
    bases = np.stack([s[0] for s in states])
    ev = vec.evaluate(
        idx,
        clip=clip[idx],
        frame=frame[idx],
        base=bases,
        base_velocity=np.stack([s[1] for s in states]),
        q=np.stack([s[2] for s in states]),
        qd=np.stack([s[3] for s in states]),
        action=last[idx],
        previous_action=previous[idx],
    )
    return ev, bases


def _joints(robots) -> np.ndarray:
    return np.stack([r.data.qpos[r.qpos] for r in robots])


def divergence(q_rapier: np.ndarray, q_mujoco: np.ndarray, joints, dt: float) -> dict:
    """Closed-loop divergence of each joint between the engines (steps x envs x joints, NaN once
    an env has fallen in either): the mean absolute difference over the window and, per env,
    which joint first differs by `DIVERGED_RAD`, and when."""
    diff = np.abs(q_mujoco - q_rapier)
    first = {}
    for k in range(diff.shape[1]):
        over = np.argwhere(np.nan_to_num(diff[:, k], nan=0.0) >= DIVERGED_RAD)
        if over.size:
            step, joint = over[np.lexsort((over[:, 1], over[:, 0]))[0]]
            first.setdefault(joints[joint], []).append(round(float(step * dt), 6))
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(diff.reshape(-1, diff.shape[-1]), axis=0)
    order = np.argsort(-np.nan_to_num(mean))
    return {
        "window_s": round(diff.shape[0] * dt, 6),
        "threshold_rad": DIVERGED_RAD,
        "first_to_diverge": {j: {"envs": len(v), "at_s": v} for j, v in sorted(first.items(), key=lambda kv: (-len(kv[1]), min(kv[1])))},
        "envs_diverged": sum(len(v) for v in first.values()),
        "mean_abs_rad": {joints[j]: round(float(mean[j]), 4) for j in order},
    }


def report(result: dict, out_dir: pathlib.Path) -> dict:
    """Prints and writes the metrics (metrics_mujoco.json) and env 0's rollout (rollout_mujoco.gif)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    m = result["metrics"]
    (out_dir / "metrics_mujoco.json").write_text(json.dumps(m, indent=1))
    print(f"evaluation in {m['engine']}:", evaluate.summary(m))
    d = m["divergence"]
    first = ", ".join(f"{j} ({v['envs']} envs, from {min(v['at_s']):.2f} s)" for j, v in d["first_to_diverge"].items()) or "none"
    print(
        f"divergence from rapier over the first {d['window_s']:.1f} s (closed loop): first past {d['threshold_rad']} rad: {first}; largest mean: {next(iter(d['mean_abs_rad'].items()), None)}"
    )
    evaluate.write_gif(result["rollout"], out_dir / "rollout_mujoco.gif")
    print(f"wrote {out_dir / 'metrics_mujoco.json'}, {out_dir / 'rollout_mujoco.gif'}")
    return m
