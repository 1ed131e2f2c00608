"""One bad client never takes the server down: the report's 36-byte request, every truncation and
single-byte changes of every golden message, sent raw over a real Zenoh session to the real
server. Each gets a reply the client decodes (an error reply, or a valid one), and a session
opened before the barrage steps afterwards exactly like a fresh one with the same seed."""

import json

import numpy as np
import pytest

from conftest import ROOT
from kinecorr_client import KinecorrError, LocalServer, ProtocolError, Session, protocol  # noqa: E402
from kinecorr_client.client import zenoh_session  # noqa: E402

GOLDEN = {k: bytes.fromhex(v) for k, v in json.loads((ROOT / "tests/golden/protocol.json").read_text()).items()}
REPORTED = bytes.fromhex("0000000002000000b97f69f7a7ef9a44020000000300d900000000000000000000740000")


@pytest.fixture(scope="module")
def server(kinecorr_bin):
    with LocalServer("--max-sessions", "4", "--max-envs", "2", cwd=str(ROOT)) as s:
        yield s


def send(z, payload: bytes):
    """The decoded reply (tag, fields), or the KinecorrError it carries."""
    for reply in z.get("kinecorr/kinecorr/open", payload=payload, timeout=30.0):
        assert reply.ok is not None, reply.err.payload.to_string()
        try:
            return protocol.decode_reply(reply.ok.payload.to_bytes())
        except KinecorrError as e:
            return e
    pytest.fail("the server did not answer: it is down")


def test_the_reported_request_is_a_malformed_reply_naming_the_field(server):
    z = zenoh_session(server.endpoint)
    e = send(z, REPORTED)
    assert isinstance(e, KinecorrError) and e.code == 1 and not e.fatal
    assert "Open.task_overrides" in e.message and "limit" in e.message
    z.close()


def variants():
    # The golden open's overrides are not TOML; this open is valid, so its changed client and
    # seed bytes open real sessions.
    messages = {**GOLDEN, "open_valid": protocol.open_request(0x0102030405060708, 1, 42, "")}
    for name, message in messages.items():
        for end in range(len(message)):
            yield f"{name}[:{end}]", message[:end]
        for at in range(len(message)):
            for b in {0x00, 0xFF, message[at] ^ 0x01, message[at] ^ 0x80} - {message[at]}:
                yield f"{name}[{at}]={b}", message[:at] + bytes([b]) + message[at + 1 :]


def test_truncated_and_changed_messages_get_replies_and_leave_sessions_alone(server):
    before = Session(server.endpoint, 2, seed=5)
    z = zenoh_session(server.endpoint)
    counts = {"error": 0, "valid": 0}
    for label, payload in variants():
        out = send(z, payload)
        if isinstance(out, KinecorrError):
            assert out.code in range(1, 8), f"{label}: {out}"
            counts["error"] += 1
            continue
        tag, fields = out
        counts["valid"] += 1
        if tag == protocol.OPENED:  # a changed client or seed is still a valid open: close it
            client = int.from_bytes(payload[8:16], "little")
            assert isinstance(send(z, protocol.close_request(fields["session"], client)), tuple)
    z.close()
    assert counts["error"] > 1000 and counts["valid"] > 10, counts
    after = Session(server.endpoint, 2, seed=5)
    assert after.first_observation.tobytes() == before.first_observation.tobytes()
    zeros = np.zeros((2, before.action_size), np.float32)
    assert before.step(zeros)["observation"].tobytes() == after.step(zeros)["observation"].tobytes()
    before.close()
    after.close()


def test_replies_the_client_cannot_decode_raise_a_protocol_error_naming_the_field():
    stepped = GOLDEN["stepped"]
    with pytest.raises(ProtocolError, match=r"Stepped.observation: length 72057594037927937 at byte 4 needs"):
        protocol.decode_reply(stepped[:4] + (2**56 + 1).to_bytes(8, "little") + stepped[12:])
    with pytest.raises(ProtocolError, match=r"reply tag 9; expected 0 to 6"):
        protocol.decode_reply(b"\x09\x00\x00\x00")
    with pytest.raises(ProtocolError, match=r"Opened.terms: length 1000000000 at byte 36 needs at least 8000000000 bytes"):
        opened = GOLDEN["opened"]
        protocol.decode_reply(opened[:36] + (10**9).to_bytes(8, "little") + opened[44:])
    with pytest.raises(ProtocolError, match="trailing"):
        protocol.decode_reply(GOLDEN["closed"] + b"\x00")
    # Every truncation of every golden reply: a ProtocolError, never another exception.
    for name in ("opened", "stepped", "observations", "inspected", "evaluated", "error"):
        for end in range(len(GOLDEN[name])):
            with pytest.raises(ProtocolError):
                protocol.decode_reply(GOLDEN[name][:end])
