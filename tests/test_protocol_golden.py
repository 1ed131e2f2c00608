"""The Python client's encoders and decoders against the golden byte vectors the Rust suite pins."""

import json
import struct

import numpy as np
import pytest

from conftest import ROOT
from kinecorr_client import protocol

GOLDEN = {k: bytes.fromhex(v) for k, v in json.loads((ROOT / "tests/golden/protocol.json").read_text()).items()}


def test_requests_encode_to_the_golden_bytes():
    assert protocol.open_request(0x0102030405060708, 2, 42, "a") == GOLDEN["open"]
    assert protocol.step_request(7, 9, np.array([1.0, -0.5])) == GOLDEN["step"]
    assert protocol.reset_request(7, 9, [0, 3]) == GOLDEN["reset"]
    assert protocol.close_request(7, 9) == GOLDEN["close"]
    assert protocol.inspect_request(7, 9, [1]) == GOLDEN["inspect"]
    evaluate = protocol.evaluate_request(7, 9, [1], [0], [12], [0, 0, 1, 0, 0, 0, 1], [0.5, 0, 0, 0, 0, 0.25], [-0.5], [2.0], [0.25], [-1.0])
    assert evaluate == GOLDEN["evaluate"]


def test_replies_decode_from_the_golden_bytes():
    tag, o = protocol.decode_reply(GOLDEN["opened"])
    assert tag == protocol.OPENED
    assert (o["session"], o["num_envs"], o["observation_size"], o["action_size"], o["episode_steps"]) == (7, 1, 2, 1, 1000)
    assert o["control_dt"] == 0.02 and o["terms"] == ["correspondence"] and o["lease_s"] == 30.0
    assert o["clips"] == ["walk", "run"]
    assert o["observation"].tolist() == [0.25, 2.0]
    tag, s = protocol.decode_reply(GOLDEN["stepped"])
    assert tag == protocol.STEPPED
    assert s["observation"].tolist() == [1.0] and s["reward"].tolist() == [0.5]
    assert s["terminated"].tolist() == [1] and s["truncated"].tolist() == [0]
    assert s["final_envs"].tolist() == [0] and s["final_observation"].tolist() == [-1.0]
    assert s["termination"].tolist() == [2] and protocol.TERMINATIONS[2] == "tilt" and s["phase"].tolist() == [0.25]
    assert s["clip"].tolist() == [1]
    assert protocol.decode_reply(GOLDEN["observations"])[1]["observation"].tolist() == [3.0]
    assert protocol.decode_reply(GOLDEN["closed"]) == (protocol.CLOSED, {})
    tag, i = protocol.decode_reply(GOLDEN["inspected"])
    assert tag == protocol.INSPECTED
    assert i["envs"].tolist() == [1] and i["steps"].tolist() == [3] and i["frame"].tolist() == [5]
    assert i["base"].tolist() == [0, 0, 1, 0, 0, 0, 1] and i["q"].tolist() == [0.5] and i["d_c"].tolist() == [2.5]
    assert i["reference_base"].tolist() == [0.25, 0, 1] and i["robot_nodes"].tolist() == [0, 0, 1, 0, 0, 0.5]
    assert i["reference_nodes"].tolist() == [0, 0, 0.75] and i["robot_edges"].tolist() == [0, 1]
    assert i["reference_edges"].tolist() == [] and i["pairs"].tolist() == [0, 1] and i["clip"].tolist() == [1]
    assert i["base_velocity"].tolist() == [0.5, 0, 0, 0, 0, -0.25] and i["qd"].tolist() == [1.5]
    tag, v = protocol.decode_reply(GOLDEN["evaluated"])
    assert tag == protocol.EVALUATED
    assert v["observation"].tolist() == [1, 2] and v["reward"].tolist() == [0.75] and v["terms"].tolist() == [0.75]
    assert v["termination"].tolist() == [1] and v["phase"].tolist() == [0.5] and v["offset"].tolist() == [-0.25]
    assert v["d_c"].tolist() == [0.125] and v["joint_error"].tolist() == [0.0625] and v["reference_base"].tolist() == [1, 0, 0.75]
    assert v["robot_nodes"].tolist() == [0, 0, 1] and v["reference_nodes"].tolist() == [0.5, 0, 1]
    with pytest.raises(protocol.KinecorrError) as e:
        protocol.decode_reply(GOLDEN["error"])
    assert e.value.code == 4 and e.value.fatal and e.value.message == "gone"


def test_arrays_are_read_without_copies():
    _, s = protocol.decode_reply(GOLDEN["stepped"])
    assert s["observation"].base is not None, "numpy views into the reply buffer"


def test_a_sessions_stepped_layout_reads_what_the_general_decoder_reads_and_hands_it_the_rest():
    layout = protocol.SteppedLayout(num_envs=1, observation_size=1, num_terms=1)
    fast, general = layout.decode(GOLDEN["stepped"]), protocol.decode_reply(GOLDEN["stepped"])[1]
    assert fast.keys() == general.keys()
    for name in general:
        assert fast[name].dtype == general[name].dtype and fast[name].tolist() == general[name].tolist(), name
    # Another session's sizes: the general decoder reads the same bytes.
    assert protocol.SteppedLayout(2, 1, 1).decode(GOLDEN["stepped"])["observation"].tolist() == [1.0]
    # A length that does not match its field: the general decoder names it.
    broken = bytearray(GOLDEN["stepped"])
    broken[4:12] = (1000).to_bytes(8, "little")
    with pytest.raises(protocol.ProtocolError, match="Stepped.observation: length 1000"):
        layout.decode(bytes(broken))
    # An error reply still raises the server's error; another reply is named.
    with pytest.raises(protocol.KinecorrError):
        layout.decode(GOLDEN["error"])
    with pytest.raises(protocol.ProtocolError, match="Observations; expected Stepped"):
        layout.decode(GOLDEN["observations"])


def stepped_bytes(n, o, t, final_envs, rows):
    """A Stepped reply for n envs, o observations and t terms, with finals for `final_envs`."""
    body = struct.pack("<I", protocol.STEPPED)
    arrays = dict(
        observation=np.arange(n * o, dtype="<f4"),
        reward=np.ones(n, "<f4"),
        terms=np.zeros(n * t, "<f4"),
        terminated=np.zeros(n, "u1"),
        truncated=np.isin(np.arange(n), final_envs).astype("u1"),
        termination=np.zeros(n, "u1"),
        phase=np.zeros(n, "<f4"),
        clip=np.zeros(n, "<u2"),
        final_envs=np.asarray(final_envs, "<u4"),
        final_observation=np.asarray(rows, "<f4").ravel(),
    )
    for name, dtype in protocol.STEPPED_FIELDS:
        a = arrays[name].astype(dtype)
        body += struct.pack("<Q", a.size) + a.tobytes()
    return body


def test_final_observations_travel_for_the_finished_envs_alone_and_come_back_dense():
    layout = protocol.SteppedLayout(num_envs=4, observation_size=3, num_terms=2)
    for finals in ([], [2], [0, 3]):
        rows = [[10.0 * e + c for c in range(3)] for e in finals]
        data = stepped_bytes(4, 3, 2, finals, rows)
        assert len(data) == layout.size + 4 * len(finals) * 4
        fast, general = layout.decode(data), protocol.decode_reply(data)[1]
        for name in general:
            assert fast[name].tolist() == general[name].tolist(), name
        dense = protocol.dense_finals(fast, 4, 3)
        assert dense.shape == (4, 3)
        for e in range(4):
            assert dense[e].tolist() == (rows[finals.index(e)] if e in finals else [0.0] * 3)
    bad = stepped_bytes(4, 3, 2, [1], [[1.0, 2.0]])
    with pytest.raises(protocol.ProtocolError, match="2 values for 1 final envs; expected 1 x 3"):
        protocol.dense_finals(layout.decode(bad), 4, 3)
    bad = stepped_bytes(4, 3, 2, [3, 1], np.zeros((2, 3)))
    with pytest.raises(protocol.ProtocolError, match="ascending env indices below 4"):
        protocol.dense_finals(layout.decode(bad), 4, 3)
