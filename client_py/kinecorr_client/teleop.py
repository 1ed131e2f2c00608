"""Teleoperation by correspondence from Python (docs/teleop.md): publish a leader's joint state
to a `kinecorr teleop` follower and read the follower's state back.

    from kinecorr_client.teleop import Teleop
    with Teleop("tcp/127.0.0.1:7450") as t:
        t.publish(q_panda)              # 9 values: 7 arm joints, 2 fingers
        state = t.follower(timeout=1)   # FollowerState: q, qd, d_c, status, message
"""

import struct
import threading
import time
from dataclasses import dataclass

import numpy as np

from .client import zenoh_session
from .protocol import _Reader

TELEOP_VERSION = 1
STATUS = {0: "following", 1: "waiting", 2: "stale", 3: "bad_leader"}


def leader_message(seq: int, q, version: int = TELEOP_VERSION) -> bytes:
    """LeaderState in bincode's classic layout: u32 version, u64 seq, u64 length, f64 values."""
    a = np.ascontiguousarray(q, dtype="<f8").ravel()
    return struct.pack("<IQQ", version, seq, a.size) + a.tobytes()


@dataclass
class FollowerState:
    cycle: int
    leader_seq: int
    status: str
    q: np.ndarray
    qd: np.ndarray
    d_c: float
    message: str


def decode_follower(data: bytes) -> FollowerState:
    r = _Reader(data, "FollowerState")
    cycle, leader_seq, status = r.unpack("<QQB", "cycle")
    q, qd = r.array("<f8", "q").copy(), r.array("<f8", "qd").copy()
    (d_c,) = r.unpack("<d", "d_c")
    message = r.string("message")
    return FollowerState(cycle, leader_seq, STATUS.get(status, str(status)), q, qd, d_c, message)


class Teleop:
    """A leader publisher and a follower subscriber on teleoperation `name` at `endpoint`."""

    def __init__(self, endpoint: str = "tcp/127.0.0.1:7450", name: str = "default"):
        self.zenoh = zenoh_session(endpoint)
        self._pub = self.zenoh.declare_publisher(f"kinecorr/teleop/{name}/leader")
        self._latest, self._cond, self.seq = None, threading.Condition(), 0
        self._sub = self.zenoh.declare_subscriber(f"kinecorr/teleop/{name}/follower", self._on_state)

    def _on_state(self, sample) -> None:
        state = decode_follower(bytes(sample.payload.to_bytes()))
        with self._cond:
            self._latest = state
            self._cond.notify_all()

    def publish(self, q) -> int:
        """Publishes the leader's joints; returns the message's seq."""
        self.seq += 1
        self._pub.put(leader_message(self.seq, q))
        return self.seq

    def publish_raw(self, payload: bytes) -> None:
        """Publishes bytes as they are (tests of bad input)."""
        self._pub.put(payload)

    def follower(self, timeout: float = 1.0, newer_than: int = -1) -> FollowerState:
        """The newest follower state (with cycle > `newer_than`), waiting up to `timeout` s."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._latest is None or self._latest.cycle <= newer_than:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"no follower state within {timeout} s")
                self._cond.wait(left)
            return self._latest

    def close(self) -> None:
        self._sub.undeclare()
        self._pub.undeclare()
        self.zenoh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
