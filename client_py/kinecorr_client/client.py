"""A session on a Kinecorr server over Zenoh (loopback by default, scouting off; mutual TLS on
`tls/` endpoints)."""

import json
import os
import pathlib
import random
import time
from dataclasses import dataclass

import numpy as np
import zenoh

from . import protocol


class KinecorrTimeout(TimeoutError):
    """The server did not answer in time (or nothing serves that key)."""


@dataclass(frozen=True)
class Tls:
    """Mutual TLS for `tls/` endpoints (PEM files): the CA certificate that signed the server's
    certificate and this client's, this client's certificate, its private key. The server's
    certificate must name the host dialled (its IP address or DNS name)."""

    ca: str
    cert: str
    key: str

    def __post_init__(self):
        for name in ("ca", "cert", "key"):
            if not pathlib.Path(getattr(self, name)).is_file():
                raise ValueError(f"Tls.{name} {getattr(self, name)}: no such file")

    def configure(self, conf: "zenoh.Config") -> None:
        for key, value in (("root_ca_certificate", self.ca), ("connect_certificate", self.cert), ("connect_private_key", self.key)):
            conf.insert_json5(f"transport/link/tls/{key}", json.dumps(str(value)))
        conf.insert_json5("transport/link/tls/enable_mtls", "true")
        conf.insert_json5("transport/link/tls/verify_name_on_connect", "true")


# Zenoh's runtimes on two threads (one receives, one sends), as `kinecorr serve` runs them
# (`kinecorr_serve::net`): a round trip crosses fewer threads, each crossing a wake-up
# (docs/protocol.md). Zenoh reads the variable once, at the process's first session; a
# ZENOH_RUNTIME of the user's own wins.
LOW_LATENCY_RUNTIME = "(rx: (worker_threads: 1), app: (handover: rx), net: (handover: rx), acc: (handover: rx))"


def zenoh_session(endpoint: str, tls: Tls | None = None) -> "zenoh.Session":
    if endpoint.startswith("tls/") and tls is None:
        raise ValueError(f"{endpoint} is a TLS endpoint: pass tls=Tls(ca, cert, key)")
    os.environ.setdefault("ZENOH_RUNTIME", LOW_LATENCY_RUNTIME)
    conf = zenoh.Config()
    if tls is not None:
        tls.configure(conf)
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", f'["{endpoint}"]')
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    try:
        return zenoh.open(conf)
    except zenoh.ZError as e:  # a Zenoh client fails at once when nothing listens there
        raise KinecorrTimeout(f"cannot connect to {endpoint}: nothing answers there ({e})") from None


def discover(endpoint: str, timeout: float = 2.0, tls: Tls | None = None) -> dict[str, int]:
    """Servers reachable through `endpoint` (a server, or a `kinecorr router` that servers
    connect to), from their liveliness announcements: {server id: env capacity at start}."""
    z = zenoh_session(endpoint, tls)
    try:
        found = {}
        for reply in z.liveliness().get("kinecorr/announce/**", timeout=timeout):
            if reply.ok is not None:
                _, _, server, capacity = str(reply.ok.key_expr).split("/", 3)
                found[server] = int(capacity)
        return dict(sorted(found.items()))
    finally:
        z.close()


class Session:
    """One session of batched envs on a server: open, step, reset, close."""

    def __init__(
        self,
        endpoint: str,
        num_envs: int,
        seed: int = 0,
        task_overrides: str = "",
        server_id: str = "kinecorr",
        timeout: float = 30.0,
        tls: Tls | None = None,
        open_timeout: float | None = None,
    ):
        """`open_timeout`: how long the open may take (default: `timeout`, at least 60 s: the first
        open of a configuration retargets its clips)."""
        self.endpoint, self.server_id, self.timeout = endpoint, server_id, timeout
        self.zenoh = zenoh_session(endpoint, tls)
        self.client = random.getrandbits(63)
        _, info = self.request(
            f"kinecorr/{server_id}/open",
            protocol.open_request(self.client, num_envs, seed, task_overrides),
            timeout=max(timeout, 60.0) if open_timeout is None else open_timeout,
        )
        self.info = info
        self.id = info["session"]
        self.num_envs, self.observation_size, self.action_size = info["num_envs"], info["observation_size"], info["action_size"]
        self.terms = info["terms"]
        self.clips = info["clips"]  # the clips imitated; `step()["clip"]` indexes this list
        self.first_observation = info["observation"].reshape(self.num_envs, self.observation_size)
        self._stepped = protocol.SteppedLayout(self.num_envs, self.observation_size, len(self.terms))
        # Held while the session lives: when this process closes or dies, Zenoh drops the token
        # and the server frees the session at once instead of when its lease runs out.
        self._token = self.zenoh.liveliness().declare_token(f"kinecorr/clients/{server_id}/{self.client}")
        # The session's requests all go to one key: a declared querier, not a get each time.
        self._querier = self.zenoh.declare_querier(self.key, timeout=timeout)
        self._await_match(min(timeout, 5.0))

    def _await_match(self, seconds: float) -> None:
        """Waits until Zenoh knows where the querier's queries go (the server's queryable). A
        new querier asks the server which queryables match; its queries go to the server until
        that question is answered and then to the queryables it learned of, and between the two
        a query can have no route at all: it goes unanswered at once (a fresh session's first
        step, about 1 in 1,000 over TLS here; tests/test_tls.py). Usually under a millisecond."""
        deadline = time.monotonic() + seconds
        while not self._querier.matching_status.matching and time.monotonic() < deadline:
            time.sleep(0.0002)

    def request(self, key: str, payload: bytes, timeout: float | None = None):
        return protocol.decode_reply(self._ask(key, payload, timeout))

    def _ask(self, key: str, payload: bytes, timeout: float | None = None) -> bytes:
        """The reply's bytes."""
        querier = getattr(self, "_querier", None)
        if querier is not None and key == self.key and timeout is None:
            replies = querier.get(payload=payload)
        else:
            replies = self.zenoh.get(key, payload=payload, timeout=timeout or self.timeout)
        for reply in replies:
            ok = reply.ok
            if ok is None:
                raise KinecorrTimeout(f"{key}: {reply.err.payload.to_string()}")
            return ok.payload.to_bytes()
        raise KinecorrTimeout(f"no server answered {key} on {self.endpoint} (none reachable, or it did not reply in {timeout or self.timeout} s)")

    @property
    def key(self) -> str:
        return f"kinecorr/{self.server_id}/session"

    def step(self, actions) -> dict:
        actions = np.asarray(actions, dtype=np.float32)
        if actions.shape != (self.num_envs, self.action_size):
            raise ValueError(f"actions of shape {actions.shape}; expected ({self.num_envs}, {self.action_size})")
        out = self._stepped.decode(self._ask(self.key, protocol.step_request(self.id, self.client, actions)))
        n, o = self.num_envs, self.observation_size
        out["observation"] = out["observation"].reshape(n, o)
        out["final_observation"] = protocol.dense_finals(out, n, o)
        del out["final_envs"]  # indices local to this session; `terminated | truncated` says the same
        out["terms"] = out["terms"].reshape(n, len(self.terms))
        out["terminated"] = out["terminated"].astype(bool)
        out["truncated"] = out["truncated"].astype(bool)
        return out

    def reset(self, envs=()) -> np.ndarray:
        _, out = self.request(self.key, protocol.reset_request(self.id, self.client, envs))
        return out["observation"].reshape(self.num_envs, self.observation_size)

    def inspect(self, envs=()) -> dict:
        """The state of some envs (all when `envs` is empty), world coordinates: base pose,
        joint angles, d_C, the reference's base, both graphs' nodes, their edges and X*."""
        _, out = self.request(self.key, protocol.inspect_request(self.id, self.client, envs))
        n = len(out["envs"])
        out["base"] = out["base"].reshape(n, 7)
        out["q"] = out["q"].reshape(n, self.action_size)
        out["reference_base"] = out["reference_base"].reshape(n, 3)
        out["base_velocity"] = out["base_velocity"].reshape(n, 6)
        out["qd"] = out["qd"].reshape(n, self.action_size)
        out["robot_nodes"] = out["robot_nodes"].reshape(n, -1, 3)
        out["reference_nodes"] = out["reference_nodes"].reshape(n, -1, 3)
        for k in ("robot_edges", "reference_edges", "pairs"):
            out[k] = out[k].reshape(-1, 2)
        return out

    def evaluate(self, envs, clip, frame, base, base_velocity, q, qd, action, previous_action) -> dict:
        """The task's observation, reward terms and fall of robot states another simulator stepped
        (one row per state: base pose x, y, z, qx, qy, qz, qw and velocity linear, angular in the
        world frame; joint positions and velocities; the action that led to the state and the one
        before), computed by the server's own step code with env `envs[k]`'s parameters; no env
        moves. Returns observation (states x observation_size), reward, terms, termination, phase,
        offset (the next step's zero-action PD targets: a policy's action `a` asks for offset +
        action_scale * a), d_c, joint_error (mean matched-node distance, m), reference_base, and
        both graphs' nodes (robot_nodes, reference_nodes: states x nodes x 3)."""
        _, out = self.request(self.key, protocol.evaluate_request(self.id, self.client, envs, clip, frame, base, base_velocity, q, qd, action, previous_action))
        m = len(np.atleast_1d(envs))
        out["observation"] = out["observation"].reshape(m, -1)
        out["terms"] = out["terms"].reshape(m, -1)
        out["offset"] = out["offset"].reshape(m, self.action_size)
        out["reference_base"] = out["reference_base"].reshape(m, 3)
        out["robot_nodes"] = out["robot_nodes"].reshape(m, -1, 3)
        out["reference_nodes"] = out["reference_nodes"].reshape(m, -1, 3)
        return out

    def close(self):
        try:
            self.request(self.key, protocol.close_request(self.id, self.client), timeout=5.0)
        except (protocol.KinecorrError, KinecorrTimeout):
            pass
        finally:
            # Undeclared before the Zenoh session closes: Zenoh frees a declaration's routing
            # state on undeclare, not always when the session just goes.
            for declared in (self._querier, self._token):
                try:
                    declared.undeclare()
                except zenoh.ZError:
                    pass
            self.zenoh.close()
