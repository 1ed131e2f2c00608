"""The wire protocol (docs/protocol.md): bincode's classic layout, read with numpy.

Little-endian fixed-width integers, a u32 tag before each enum variant, a u64 length before each
sequence or string, f32 arrays as raw bytes.
"""

import struct

import numpy as np

PROTOCOL_VERSION = 2

# Request and reply variant tags, in the order of the Rust enums.
OPEN, STEP, RESET, CLOSE, INSPECT = range(5)
OPENED, STEPPED, OBSERVATIONS, CLOSED, ERROR, INSPECTED = range(6)

CODES = {1: "MALFORMED", 2: "TOO_LARGE", 3: "VERSION", 4: "UNKNOWN_SESSION", 5: "NOT_YOURS", 6: "BAD_REQUEST", 7: "CAPACITY", 8: "INTERNAL"}


class KinecorrError(RuntimeError):
    """An error reply from the server. `fatal` means the session is gone: open a new one."""

    def __init__(self, code: int, fatal: bool, message: str):
        super().__init__(f"{CODES.get(code, code)}: {message}")
        self.code, self.fatal, self.message = code, fatal, message


def _string(s: str) -> bytes:
    b = s.encode()
    return struct.pack("<Q", len(b)) + b


def _f32s(a) -> bytes:
    a = np.ascontiguousarray(a, dtype="<f4").ravel()
    return struct.pack("<Q", a.size) + a.tobytes()


def open_request(client: int, num_envs: int, seed: int, task_overrides: str = "", version: int = PROTOCOL_VERSION) -> bytes:
    return struct.pack("<IIQIQ", OPEN, version, client, num_envs, seed) + _string(task_overrides)


def step_request(session: int, client: int, actions) -> bytes:
    return struct.pack("<IQQ", STEP, session, client) + _f32s(actions)


def reset_request(session: int, client: int, envs=()) -> bytes:
    e = np.asarray(envs, dtype="<u4")
    return struct.pack("<IQQQ", RESET, session, client, e.size) + e.tobytes()


def close_request(session: int, client: int) -> bytes:
    return struct.pack("<IQQ", CLOSE, session, client)


def inspect_request(session: int, client: int, envs=()) -> bytes:
    e = np.asarray(envs, dtype="<u4")
    return struct.pack("<IQQQ", INSPECT, session, client, e.size) + e.tobytes()


INSPECTED_FIELDS = (("envs", "<u4"), ("steps", "<u4"), ("frame", "<u4"), ("base", "<f4"), ("q", "<f4"), ("d_c", "<f4"), ("reference_base", "<f4"),
                    ("robot_nodes", "<f4"), ("reference_nodes", "<f4"), ("robot_edges", "<u4"), ("reference_edges", "<u4"), ("pairs", "<u4"))


class _Reader:
    def __init__(self, data: bytes):
        self.data, self.at = memoryview(data), 0

    def unpack(self, fmt: str):
        v = struct.unpack_from(fmt, self.data, self.at)
        self.at += struct.calcsize(fmt)
        return v

    def array(self, dtype: str) -> np.ndarray:
        (n,) = self.unpack("<Q")
        a = np.frombuffer(self.data, dtype=dtype, count=n, offset=self.at)
        self.at += a.nbytes
        return a

    def string(self) -> str:
        (n,) = self.unpack("<Q")
        s = bytes(self.data[self.at : self.at + n]).decode()
        self.at += n
        return s


def decode_reply(data: bytes) -> tuple[int, dict]:
    """Returns (tag, fields); an error reply raises KinecorrError."""
    r = _Reader(data)
    (tag,) = r.unpack("<I")
    if tag == OPENED:
        session, num_envs, obs, act, steps, control_dt = r.unpack("<QIIIId")
        (n_terms,) = r.unpack("<Q")
        terms = [r.string() for _ in range(n_terms)]
        (lease,) = r.unpack("<d")
        fields = dict(session=session, num_envs=num_envs, observation_size=obs, action_size=act, episode_steps=steps, control_dt=control_dt, terms=terms, lease_s=lease, observation=r.array("<f4"))
    elif tag == STEPPED:
        fields = dict(observation=r.array("<f4"), reward=r.array("<f4"), terms=r.array("<f4"), terminated=r.array("u1"), truncated=r.array("u1"), final_observation=r.array("<f4"))
    elif tag == OBSERVATIONS:
        fields = dict(observation=r.array("<f4"))
    elif tag == CLOSED:
        fields = {}
    elif tag == INSPECTED:
        fields = {name: r.array(dtype) for name, dtype in INSPECTED_FIELDS}
    elif tag == ERROR:
        code, fatal = r.unpack("<I?")
        raise KinecorrError(code, fatal, r.string())
    else:
        raise ValueError(f"unknown reply tag {tag}")
    if r.at != len(data):
        raise ValueError(f"{len(data) - r.at} trailing bytes in reply")
    return tag, fields
