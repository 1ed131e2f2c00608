"""Gymnasium environments backed by a Kinecorr server.

`gym.make("kinecorr/H1Imitation-v0", endpoint=...)` gives one env; `gym.make_vec(...,
num_envs=N, vectorization_mode="vector_entry_point")` a vectorised env whose N envs live in one
server session and step in one request. With no endpoint a local server is started (the
`kinecorr` binary from $KINECORR_BIN or PATH) and stopped on close. `kinecorr/Imitation-v0` is
the same env for any robot: `robot`, `task_config`, `retarget_config` and `motion` name the
local server's files (H1's when left out, so `kinecorr/H1Imitation-v0` is its default).
"""

import os
import time
from concurrent.futures import ThreadPoolExecutor

import gymnasium as gym
import numpy as np
from gymnasium.vector.utils import batch_space

from . import protocol
from .client import KinecorrTimeout, Session, discover
from .server import LocalServer

ACTION_BOUND = 5.0  # actions are offsets in units of action_scale (0.25 rad by default)
RETRY_S = 0.5  # between attempts to reopen a lost session


class ServerLost(RuntimeError):
    """A server stopped answering and no server took its envs back within the grace period."""


def _lost(e: Exception) -> bool:
    """Does `e` say the session's server is gone (dead, or restarted without the session)?"""
    return isinstance(e, KinecorrTimeout) or (isinstance(e, protocol.KinecorrError) and e.code == 4)


def local_server_args(server_args=(), robot=None, task_config=None, retarget_config=None, motion=None) -> tuple:
    """A local server's arguments: `server_args` plus the robot's URDF, task config, retargeting
    config and clips (a path or a list of paths) where given."""
    args = list(server_args)
    for flag, value in (("--robot", robot), ("--config", task_config), ("--retarget-config", retarget_config)):
        if value is not None:
            args += [flag, str(value)]
    motions = [] if motion is None else [motion] if isinstance(motion, (str, os.PathLike)) else list(motion)
    for m in motions:
        args += ["--motion", str(m)]
    return tuple(args)


class _Remote:
    """A session plus, when no endpoint is given, the local server it runs on."""

    def __init__(self, endpoint, num_envs, seed, task_overrides, server_args, server_id="kinecorr", tls=None):
        self.server, self.server_args, self.tls = None, server_args, tls
        if endpoint is None:
            self.server = LocalServer(*server_args)
            endpoint = self.server.endpoint
        self.endpoint, self.num_envs, self.task_overrides, self.server_id = endpoint, num_envs, task_overrides, server_id
        self.seed = seed or 0
        self.session = Session(endpoint, num_envs, self.seed, task_overrides, server_id=server_id, tls=tls)

    def reopen(self, seed):
        self.session.close()
        self.seed = seed
        self.session = Session(self.endpoint, self.num_envs, seed, self.task_overrides, server_id=self.server_id, tls=self.tls)

    def recover(self, grace_s: float, others=(), no_room: str = "fail"):
        """Reopens the session after its server was lost: on the same server when it answers
        again within `grace_s` (a local server this client started is restarted), else on one of
        `others` (server ids behind the same router) that has room. The envs restart from reset
        with the session's first seed. Raises ServerLost when none takes them in time."""
        lost = f"{self.server_id} at {self.endpoint}"
        try:
            self.session.zenoh.close()
        except Exception:  # noqa: BLE001 (the old Zenoh session may already be gone)
            pass
        self.session = None
        if self.server is not None and self.server.proc.poll() is not None:
            self.server.close()  # it died: this client started it, so it starts it again
            self.server = LocalServer(*self.server_args)
            self.endpoint = self.server.endpoint
        deadline, no_room_seen = time.monotonic() + grace_s, None
        while True:
            for server_id in [self.server_id, *[o for o in others if o != self.server_id]]:
                try:
                    self.session = Session(
                        self.endpoint, self.num_envs, self.seed, self.task_overrides, server_id=server_id, timeout=max(1.0, min(30.0, grace_s)), tls=self.tls
                    )
                    self.server_id = server_id
                    return
                except protocol.KinecorrError as e:
                    if e.code != 7:  # CAPACITY: try another, or wait
                        raise
                    no_room_seen = f"{server_id}: {e.message}"
                    if no_room == "fail":
                        raise ServerLost(f"{lost} was lost and no other server has room for its {self.num_envs} envs ({no_room_seen})") from e
                except KinecorrTimeout:
                    pass
            if time.monotonic() >= deadline:
                why = f"; the others had no room ({no_room_seen})" if no_room_seen else ""
                raise ServerLost(f"{lost} stopped answering and no server took its {self.num_envs} envs back within {grace_s:g} s{why}")
            time.sleep(RETRY_S)

    def close(self):
        if self.session is not None:
            self.session.close()
            self.session = None
        if self.server is not None:
            self.server.close()
            self.server = None


def _spaces(session):
    obs = gym.spaces.Box(-np.inf, np.inf, (session.observation_size,), np.float32)
    act = gym.spaces.Box(-ACTION_BOUND, ACTION_BOUND, (session.action_size,), np.float32)
    return obs, act


class ImitationEnv(gym.Env):
    """A robot imitating a human clip; reward exp(-d_C / sigma) (docs/task.md). The robot is the
    server's (a local server's: `robot`, `task_config`, `retarget_config`, `motion`; Unitree H1
    by default).

    Observation: 141 float32 for H1 (docs/task.md; the server says its size). Action: one joint
    target offset per actuated joint (19 for H1) in units of the task's action_scale. Episodes end on falls (terminated) or at the episode length (truncated).
    `info["terms"]` holds each reward term's value; `info["termination"]` why an episode ended
    early ("none", "height", "tilt", "tracking", "physics"), `info["phase"]` the step's place in
    the clip's cycle, `info["clip"]` the name of the step's clip (`clips` lists the session's).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}

    def __init__(
        self,
        endpoint: str | None = None,
        seed: int = 0,
        task_overrides: str = "",
        server_args: tuple = (),
        render_mode: str | None = None,
        robot=None,
        task_config=None,
        retarget_config=None,
        motion=None,
        tls=None,
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode {render_mode!r}; expected None or one of {self.metadata['render_modes']}")
        if render_mode == "human":
            _check_display()
        self.render_mode = render_mode
        self._remote = _Remote(endpoint, 1, seed, task_overrides, local_server_args(server_args, robot, task_config, retarget_config, motion), tls=tls)
        self.observation_space, self.action_space = _spaces(self._remote.session)
        self.clips = self._remote.session.clips
        self._pending = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            self._remote.reopen(seed)
            obs = self._remote.session.first_observation[0]
        elif self._pending is not None:
            obs = self._pending  # the server already began the next episode
        else:
            obs = self._remote.session.reset()[0]
        self._pending = None
        return obs.copy(), {}

    def step(self, action):
        out = self._remote.session.step(np.asarray(action, np.float32).reshape(1, -1))
        terminated, truncated = bool(out["terminated"][0]), bool(out["truncated"][0])
        obs = out["observation"][0]
        if terminated or truncated:
            self._pending = obs.copy()
            obs = out["final_observation"][0]
        info = {
            "terms": dict(zip(self._remote.session.terms, out["terms"][0].tolist(), strict=True)),
            "phase": float(out["phase"][0]),
            "clip": self.clips[int(out["clip"][0])],
            "termination": protocol.TERMINATIONS.get(int(out["termination"][0]), "unknown"),
        }
        return obs.copy(), float(out["reward"][0]), terminated, truncated, info

    def render(self):
        """The robot, the reference person and X* (`render.frame`): an RGB array for
        "rgb_array"; shown in a window for "human"."""
        if self.render_mode is None:
            return None
        from . import render

        image = render.frame(self._remote.session.inspect([0]))
        if self.render_mode == "rgb_array":
            return image
        import matplotlib.pyplot as plt

        if getattr(self, "_figure", None) is None:
            plt.ion()
            self._figure = plt.imshow(image)
            plt.axis("off")
        else:
            self._figure.set_data(image)
        plt.pause(0.001)
        return None

    def close(self):
        self._remote.close()


def _check_display():
    """ "human" rendering needs a display: say so at construction, not at the first frame."""
    import os

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise RuntimeError('render_mode="human" needs a display (DISPLAY or WAYLAND_DISPLAY is not set); use render_mode="rgb_array" to get frames instead')


class RemoteVecEnv(gym.vector.VectorEnv):
    """N envs in server sessions, each session stepped with one request.

    `endpoint` may be a list: the envs are spread over one session per server (as evenly as
    possible) and all sessions step concurrently, so two servers give one trainer twice the envs.
    Or one endpoint (a `kinecorr router`) and `servers`: a list of server ids behind it, or
    "discover" for every server that announces itself there.
    `autoreset_mode=gym.vector.AutoresetMode.NEXT_STEP` (or "NextStep") gives gymnasium's
    NEXT_STEP instead, which its vector observation wrappers need: a finished env returns its
    final observation, and the next step resets it (that step's action unused; reward 0).
    Default auto-reset mode SAME_STEP: an env that finishes is reset inside the step; the returned
    observation is its new episode's first, the finished episode's last is in
    `info["final_obs"]` (masked by `info["_final_obs"]`). `info["terms"]` is N x terms;
    `info["termination"]` (N, u8: 0 none, 1 height, 2 tilt, 3 tracking, 4 physics) and
    `info["phase"]` (N) as in `protocol.TERMINATIONS` and `Stepped`; `info["clip"]` (N) the
    step's clip, an index into `clips` (the session's clip names).
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        endpoint=None,
        seed: int = 0,
        task_overrides: str = "",
        server_args: tuple = (),
        servers=None,
        reconnect_s: float = 30.0,
        no_room: str = "fail",
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
        robot=None,
        task_config=None,
        retarget_config=None,
        motion=None,
        tls=None,
        **kwargs,
    ):
        modes = {m.value: m for m in (gym.vector.AutoresetMode.SAME_STEP, gym.vector.AutoresetMode.NEXT_STEP)}
        mode = modes.get(getattr(autoreset_mode, "value", autoreset_mode))
        if mode is None:
            raise ValueError(f"autoreset_mode={autoreset_mode!r}: expected one of {sorted(modes)}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self._next_step = mode == gym.vector.AutoresetMode.NEXT_STEP
        self._pending = np.zeros(num_envs, bool)  # NEXT_STEP: envs whose episode ended last step
        if no_room not in ("fail", "wait"):
            raise ValueError(f'no_room={no_room!r}: expected "fail" or "wait"')
        if not reconnect_s >= 0:
            raise ValueError(f"reconnect_s={reconnect_s}: expected a number of seconds >= 0")
        self.reconnect_s, self.no_room = float(reconnect_s), no_room
        self._discover, self._ids = servers == "discover", [] if servers in (None, "discover") else list(servers)
        endpoints = endpoint if isinstance(endpoint, (list, tuple)) else [endpoint]
        # (endpoint, server id) per server: one per endpoint, or the given or discovered ids
        # behind one endpoint (a router that several servers connect to).
        if servers is None:
            targets = [(e, "kinecorr") for e in endpoints]
        else:
            if len(endpoints) != 1 or endpoints[0] is None:
                raise ValueError("servers= needs exactly one endpoint (a router or a server) to reach them through")
            ids = list(discover(endpoints[0], tls=tls)) if servers == "discover" else list(servers)
            if not ids:
                raise ValueError(f"no Kinecorr server announced itself through {endpoints[0]}")
            targets = [(endpoints[0], i) for i in ids]
        if len(targets) > num_envs:
            raise ValueError(f"{len(targets)} servers for {num_envs} envs: expected at least one env per server")
        shares = [num_envs // len(targets) + (k < num_envs % len(targets)) for k in range(len(targets))]
        # Env j of the whole batch keeps seed + j wherever it lives.
        offsets = np.concatenate([[0], np.cumsum(shares)[:-1]]).astype(int)
        server_args = local_server_args(server_args, robot, task_config, retarget_config, motion)
        self.tls = tls
        self._remotes = [
            _Remote(e, n, seed + int(o), task_overrides, server_args, server_id=i, tls=tls) for (e, i), n, o in zip(targets, shares, offsets, strict=True)
        ]
        self._pool = ThreadPoolExecutor(max_workers=len(self._remotes)) if len(self._remotes) > 1 else None
        s = self._remotes[0].session
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(s)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.term_names = s.terms
        self.clips = s.clips
        self._bounds = np.concatenate([[0], np.cumsum(shares)]).astype(int)
        self._last_obs = np.concatenate([r.session.first_observation for r in self._remotes])

    def _each(self, fn):
        if self._pool is None:
            return [fn(0, self._remotes[0])]
        return list(self._pool.map(lambda kr: fn(*kr), enumerate(self._remotes)))

    def reset(self, *, seed=None, options=None):
        self._pending[:] = False
        if seed is not None:
            base = int(seed if np.isscalar(seed) else seed[0])
            self._each(lambda k, r: r.reopen(base + int(self._bounds[k])))
            self._last_obs = np.concatenate([r.session.first_observation for r in self._remotes])
            return self._last_obs, {}
        self._last_obs = np.concatenate(self._each(lambda k, r: r.session.reset()))
        return self._last_obs, {}

    def step(self, actions):
        actions = np.asarray(actions, np.float32)
        outs = self._each(lambda k, r: self._step_one(k, r, actions[self._bounds[k] : self._bounds[k + 1]]))
        cat = {key: np.concatenate([o[key] for o in outs]) for key in outs[0]}
        if self._next_step:
            return self._as_next_step(cat)
        self._last_obs = cat["observation"]
        done = cat["terminated"] | cat["truncated"]
        info = {
            "terms": cat["terms"],
            "final_obs": cat["final_observation"],
            "_final_obs": done,
            "termination": cat["termination"],
            "phase": cat["phase"],
            "clip": cat["clip"],
            "reconnected": cat["reconnected"],
        }
        return cat["observation"], cat["reward"], cat["terminated"], cat["truncated"], info

    def _as_next_step(self, cat):
        """NEXT_STEP from the server's same-step resets: an env that finishes returns its final
        observation; at the next step it is reset again on the server (so its state is the one
        observed; its action and that step are unused) and returns the new episode's first
        observation, reward 0, neither terminated nor truncated."""
        pending = self._pending
        done = (cat["terminated"] | cat["truncated"]) & ~pending
        obs = np.where(done[:, None], cat["final_observation"], cat["observation"])
        if pending.any():
            obs[pending] = self._reset_envs(np.flatnonzero(pending))[pending]
            for key in ("reward", "terms", "phase", "termination"):  # the clip stays: the new episode's is unknown here
                cat[key][pending] = 0
            cat["terminated"][pending] = cat["truncated"][pending] = False
        self._pending = done
        self._last_obs = obs
        info = {"terms": cat["terms"], "termination": cat["termination"], "phase": cat["phase"], "clip": cat["clip"], "reconnected": cat["reconnected"]}
        return obs, cat["reward"], cat["terminated"], cat["truncated"], info

    def _reset_envs(self, envs):
        """Resets the given envs of the whole batch on their servers; all N observations."""
        out = self._last_obs.copy()
        for k, r in enumerate(self._remotes):
            lo, hi = self._bounds[k], self._bounds[k + 1]
            mine = [int(e - lo) for e in envs if lo <= e < hi]
            if mine:
                out[lo:hi] = r.session.reset(mine)
        return out

    def _step_one(self, k, r, actions):
        """One session's step; when its server is lost, the session reopened (`_Remote.recover`)
        and its envs reported as time-outs whose next observation is the new episode's first."""
        try:
            out = r.session.step(actions)
            out["reconnected"] = np.zeros(r.num_envs, bool)
            return out
        except Exception as e:  # noqa: BLE001 (only a lost server is recovered; the rest re-raised)
            if not _lost(e) or self.reconnect_s <= 0:
                if _lost(e):
                    raise ServerLost(f"{r.server_id} at {r.endpoint} was lost ({e}); reconnect_s = 0 does not wait for it") from e
                raise
        others = self._ids
        if self._discover:
            try:
                others = list(discover(r.endpoint, tls=self.tls))
            except KinecorrTimeout:  # the router itself is down: wait for it in recover
                others = []
        r.recover(self.reconnect_s, others, self.no_room)
        n, last = r.num_envs, self._last_obs[self._bounds[k] : self._bounds[k + 1]]
        return {
            "observation": r.session.first_observation,
            "reward": np.zeros(n, np.float32),
            "terms": np.zeros((n, len(self.term_names)), np.float32),
            "terminated": np.zeros(n, bool),
            "truncated": np.ones(n, bool),
            "final_observation": last,
            "termination": np.zeros(n, np.uint8),
            "phase": np.zeros(n, np.float32),
            "clip": np.zeros(n, np.uint16),
            "reconnected": np.ones(n, bool),
        }

    @property
    def control_dt(self) -> float:
        """Seconds per step."""
        return float(self._remotes[0].session.info["control_dt"])

    def inspect(self) -> dict:
        """The world state of all N envs (`Session.inspect`), rows in env order; the graph
        structure (`robot_edges`, `reference_edges`, `pairs`) is the first server's."""
        outs = self._each(lambda k, r: r.session.inspect())
        cat = {
            key: np.concatenate([o[key] for o in outs])
            for key in ("steps", "clip", "frame", "base", "q", "d_c", "reference_base", "robot_nodes", "reference_nodes", "base_velocity", "qd")
        }
        cat["envs"] = np.concatenate([o["envs"] + self._bounds[k] for k, o in enumerate(outs)])
        for key in ("robot_edges", "reference_edges", "pairs"):
            cat[key] = outs[0][key]
        return cat

    def evaluate(self, envs, **state) -> dict:
        """`Session.evaluate` of states another simulator stepped, state k scored by env
        `envs[k]` (an index over all N envs, on whichever server holds it): each state's
        observation, reward, terms, termination, phase, offset, d_c, joint_error and
        reference_base, rows in the order given."""
        envs = np.asarray(envs, dtype=np.int64)
        rows = {key: np.asarray(v) for key, v in state.items()}
        server = np.searchsorted(self._bounds, envs, side="right") - 1
        if envs.size and (envs.min() < 0 or envs.max() >= self.num_envs):
            raise ValueError(f"envs {envs.tolist()}: expected indices below {self.num_envs}")
        out = {}
        for k in np.unique(server):
            mine = np.flatnonzero(server == k)
            part = self._remotes[k].session.evaluate(envs[mine] - self._bounds[k], **{key: v[mine] for key, v in rows.items()})
            for key, v in part.items():
                out.setdefault(key, np.zeros((len(envs),) + v.shape[1:], v.dtype))[mine] = v
        return out

    def close_extras(self, **kwargs):
        self._each(lambda k, r: r.close())
        if self._pool is not None:
            self._pool.shutdown()


H1ImitationEnv = ImitationEnv  # the name of `kinecorr/H1Imitation-v0`'s class before any robot could be served
