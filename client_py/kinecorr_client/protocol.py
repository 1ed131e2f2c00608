"""The wire protocol (docs/protocol.md): bincode's classic layout, read with numpy.

Little-endian fixed-width integers, a u32 tag before each enum variant, a u64 length before each
sequence or string, f32 arrays as raw bytes.
"""

import struct

import numpy as np

PROTOCOL_VERSION = 6

# Request and reply variant tags, in the order of the Rust enums.
OPEN, STEP, RESET, CLOSE, INSPECT, EVALUATE = range(6)
OPENED, STEPPED, OBSERVATIONS, CLOSED, ERROR, INSPECTED, EVALUATED = range(7)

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


def _f64s(a) -> bytes:
    a = np.ascontiguousarray(a, dtype="<f8").ravel()
    return struct.pack("<Q", a.size) + a.tobytes()


def _u32s(a) -> bytes:
    a = np.ascontiguousarray(a, dtype="<u4").ravel()
    return struct.pack("<Q", a.size) + a.tobytes()


def evaluate_request(session: int, client: int, envs, clip, frame, base, base_velocity, q, qd, action, previous_action) -> bytes:
    """States another simulator stepped, one row per state (docs/protocol.md, Evaluate): the env
    whose parameters score each, its clip and reference frame, base pose (x, y, z, qx, qy, qz, qw)
    and velocity (linear, angular; world), joint positions and velocities, the action that led to
    it and the one before."""
    return (
        struct.pack("<IQQ", EVALUATE, session, client)
        + _u32s(envs)
        + _u32s(clip)
        + _u32s(frame)
        + _f64s(base)
        + _f64s(base_velocity)
        + _f64s(q)
        + _f64s(qd)
        + _f32s(action)
        + _f32s(previous_action)
    )


STEPPED_FIELDS = (
    ("observation", "<f4"),
    ("reward", "<f4"),
    ("terms", "<f4"),
    ("terminated", "u1"),
    ("truncated", "u1"),
    ("termination", "u1"),
    ("phase", "<f4"),
    ("clip", "<u2"),
    # The envs whose episode ended this step, and their final observations (rows for those alone).
    ("final_envs", "<u4"),
    ("final_observation", "<f4"),
)
# The fields of a Stepped reply that have one size per session (every one before final_envs).
_FIXED = STEPPED_FIELDS[:-2]
INSPECTED_FIELDS = (
    ("envs", "<u4"),
    ("steps", "<u4"),
    ("frame", "<u4"),
    ("base", "<f4"),
    ("q", "<f4"),
    ("d_c", "<f4"),
    ("reference_base", "<f4"),
    ("robot_nodes", "<f4"),
    ("reference_nodes", "<f4"),
    ("robot_edges", "<u4"),
    ("reference_edges", "<u4"),
    ("pairs", "<u4"),
    ("clip", "<u4"),
    ("base_velocity", "<f4"),
    ("qd", "<f4"),
)
EVALUATED_FIELDS = (
    ("observation", "<f4"),
    ("reward", "<f4"),
    ("terms", "<f4"),
    ("termination", "u1"),
    ("phase", "<f4"),
    ("offset", "<f4"),
    ("d_c", "<f4"),
    ("joint_error", "<f4"),
    ("reference_base", "<f4"),
    ("robot_nodes", "<f4"),
    ("reference_nodes", "<f4"),
)


# Stepped.termination: why an episode ended early.
# Why an episode ended early, by code: the task's `Termination` table (server/task/src/env.rs),
# checked against `kinecorr contract`'s termination causes (tests/test_shipped_policy.py).
TERMINATIONS = {0: "none", 1: "height", 2: "tilt", 3: "tracking", 4: "physics"}


class ProtocolError(ValueError):
    """A reply that does not decode: names the field, what it found and what it expected."""


class _Reader:
    """Reads a reply; every length is checked against the bytes left before anything is read."""

    def __init__(self, data: bytes, message: str = "reply"):
        self.data, self.at, self.message = memoryview(data), 0, message

    def fail(self, field: str, what: str):
        raise ProtocolError(f"{self.message}.{field}: {what}")

    def unpack(self, fmt: str, field: str):
        size = struct.calcsize(fmt)
        if size > len(self.data) - self.at:
            self.fail(field, f"needs {size} bytes at byte {self.at}; the reply has {len(self.data) - self.at} left")
        v = struct.unpack_from(fmt, self.data, self.at)
        self.at += size
        return v

    def length(self, field: str, item_bytes: int) -> int:
        at = self.at
        (n,) = self.unpack("<Q", field)
        left = len(self.data) - self.at
        if n * item_bytes > left:
            self.fail(field, f"length {n} at byte {at} needs at least {n * item_bytes} bytes; the reply has {left} left")
        return n

    def array(self, dtype: str, field: str) -> np.ndarray:
        dt = np.dtype(dtype)
        n = self.length(field, dt.itemsize)
        a = np.frombuffer(self.data, dtype=dt, count=n, offset=self.at)
        self.at += a.nbytes
        return a

    def string(self, field: str) -> str:
        n = self.length(field, 1)
        raw = bytes(self.data[self.at : self.at + n])
        try:
            s = raw.decode()
        except UnicodeDecodeError as e:
            self.fail(field, f"the string at byte {self.at} is not UTF-8 ({e.reason})")
        self.at += n
        return s


_REPLY_NAMES = {
    OPENED: "Opened",
    STEPPED: "Stepped",
    OBSERVATIONS: "Observations",
    CLOSED: "Closed",
    ERROR: "Error",
    INSPECTED: "Inspected",
    EVALUATED: "Evaluated",
}


class SteppedLayout:
    """A session's Stepped replies all begin with one layout (its sizes are fixed at Open): the
    tag and every length of that part read in one `struct` call and each array at its known
    offset, a quarter of the time of `decode_reply`; then the finished envs' indices and rows.
    Bytes of another length, tag or field length go to `decode_reply`, which checks everything."""

    def __init__(self, num_envs: int, observation_size: int, num_terms: int):
        n, o = num_envs, observation_size
        sizes = dict(observation=n * o, terms=n * num_terms)
        self.fields, fmt, at = [], "<I", 4
        for name, dtype in _FIXED:
            count, item = sizes.get(name, n), np.dtype(dtype).itemsize
            self.fields.append((name, np.dtype(dtype), count, at + 8))
            fmt += f"Q{count * item}x"
            at += 8 + count * item
        self.prefix, self.header = at, struct.Struct(fmt)
        self.size = at + 16  # a reply in which no episode ended
        self.expected = (STEPPED, *(count for _, _, count, _ in self.fields))
        self.num_envs, self.observation_size = n, o

    def decode(self, data: bytes) -> dict:
        at, n, o = self.prefix, self.num_envs, self.observation_size
        if len(data) >= at + 16 and self.header.unpack_from(data) == self.expected:
            (k,) = struct.unpack_from("<Q", data, at)
            if k <= n and len(data) == at + 16 + 4 * k + 4 * k * o and struct.unpack_from("<Q", data, at + 8 + 4 * k)[0] == k * o:
                out = {name: np.frombuffer(data, dtype, count, off) for name, dtype, count, off in self.fields}
                out["final_envs"] = np.frombuffer(data, "<u4", k, at + 8)
                out["final_observation"] = np.frombuffer(data, "<f4", k * o, at + 16 + 4 * k)
                return out
        tag, fields = decode_reply(data)
        if tag != STEPPED:
            raise ProtocolError(f"reply to a step: {_REPLY_NAMES[tag]}; expected Stepped")
        return fields


def dense_finals(fields: dict, num_envs: int, observation_size: int) -> np.ndarray:
    """`final_observation` as num_envs x observation_size rows (zeros where no episode ended), from
    the reply's rows for `final_envs` alone; a reply whose two fields disagree is a ProtocolError."""
    envs, rows = fields["final_envs"], fields["final_observation"]
    if rows.size != envs.size * observation_size:
        raise ProtocolError(f"Stepped.final_observation: {rows.size} values for {envs.size} final envs; expected {envs.size} x {observation_size}")
    if envs.size and (int(envs.max()) >= num_envs or np.any(np.diff(envs.astype(np.int64)) <= 0)):
        raise ProtocolError(f"Stepped.final_envs: {envs.tolist()}; expected ascending env indices below {num_envs}")
    out = np.zeros((num_envs, observation_size), np.float32)
    out[envs] = rows.reshape(envs.size, observation_size)
    return out


def decode_reply(data: bytes) -> tuple[int, dict]:
    """Returns (tag, fields); an error reply raises KinecorrError, undecodable bytes ProtocolError."""
    r = _Reader(data)
    (tag,) = r.unpack("<I", "tag")
    if tag not in _REPLY_NAMES:
        raise ProtocolError(f"reply tag {tag}; expected 0 to {len(_REPLY_NAMES) - 1} ({', '.join(_REPLY_NAMES.values())})")
    r.message = _REPLY_NAMES[tag]
    if tag == OPENED:
        session, num_envs, obs, act, steps, control_dt = r.unpack("<QIIIId", "session to control_dt")
        n_terms = r.length("terms", 8)
        terms = [r.string("terms") for _ in range(n_terms)]
        n_clips = r.length("clips", 8)
        clips = [r.string("clips") for _ in range(n_clips)]
        (lease,) = r.unpack("<d", "lease_s")
        fields = dict(
            session=session,
            num_envs=num_envs,
            observation_size=obs,
            action_size=act,
            episode_steps=steps,
            control_dt=control_dt,
            terms=terms,
            clips=clips,
            lease_s=lease,
            observation=r.array("<f4", "observation"),
        )
    elif tag == STEPPED:
        fields = {name: r.array(dtype, name) for name, dtype in STEPPED_FIELDS}
    elif tag == OBSERVATIONS:
        fields = dict(observation=r.array("<f4", "observation"))
    elif tag == CLOSED:
        fields = {}
    elif tag == INSPECTED:
        fields = {name: r.array(dtype, name) for name, dtype in INSPECTED_FIELDS}
    elif tag == EVALUATED:
        fields = {name: r.array(dtype, name) for name, dtype in EVALUATED_FIELDS}
    else:
        code, fatal = r.unpack("<IB", "code and fatal")
        if fatal > 1:
            r.fail("fatal", f"a bool is 0 or 1, not {fatal}")
        message = r.string("message")
        if r.at != len(data):
            raise ProtocolError(f"Error: {len(data) - r.at} trailing bytes after the message")
        raise KinecorrError(code, bool(fatal), message)
    if r.at != len(data):
        raise ProtocolError(f"{r.message}: {len(data) - r.at} trailing bytes after the message")
    return tag, fields
