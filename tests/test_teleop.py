"""`kinecorr teleop` end to end over Zenoh on loopback: a leader published from Python is
followed (the follower's state read back), every bad leader input is a clear status that never
moves the follower, a silent leader makes it hold still, and the scripted leader's run keeps the
limits and clears the obstacle, with commands a simulated UR10e tracks (its report)."""

import json
import subprocess
import time

import numpy as np
import pytest

from kinecorr_client.server import free_port
from kinecorr_client.teleop import Teleop

HOME = [0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853, 0.04, 0.04]


@pytest.fixture
def teleop(kinecorr_bin, tmp_path):
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    proc = subprocess.Popen(
        [kinecorr_bin, "teleop", "--listen", endpoint, "--name", "t", "--report", str(tmp_path / "report.json")],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert "kinecorr: teleop t" in proc.stdout.readline()
    yield endpoint, proc
    proc.terminate()
    proc.wait(timeout=10)


def drive(t, q, seconds):
    """Publishes `q` (a list, or a function of the time since start) at about 200 Hz for
    `seconds`; returns the newest follower state."""
    start = time.monotonic()
    while (now := time.monotonic() - start) < seconds:
        t.publish(q(now) if callable(q) else q)
        time.sleep(0.005)
    return t.follower(timeout=2)


def settle(t, seconds):
    """Follower states for `seconds` of wall time."""
    end, out, last = time.monotonic() + seconds, [], -1
    while time.monotonic() < end:
        s = t.follower(timeout=2, newer_than=last)
        last = s.cycle
        out.append(s)
    return out


def test_a_python_leader_is_followed_and_bad_input_never_moves_the_follower(teleop):
    endpoint, proc = teleop
    with Teleop(endpoint, "t") as t:
        first = t.follower(timeout=5)
        assert first.status == "waiting" and first.q.shape == (6,)
        # The leader's first joint turns 0.3 rad: the follower's base joint turns with it.
        s = drive(t, lambda now: [0.3 * min(1.0, now / 0.5)] + HOME[1:], 1.5)
        assert s.status == "following" and t.seq - s.leader_seq <= 2
        assert s.q[0] > 0.2 and s.d_c < 0.05, s
        # Bad leader input: the wrong joint count, NaN, an old version, garbage bytes.
        held = s.q.copy()
        for bad, why in [(HOME[:7], "7 joint values; expected 9"), (HOME[:2] + [float("nan")] + HOME[3:], "joint 2 is NaN")]:
            t.publish(bad)
            s = settle(t, 0.2)[-1]
            assert s.status == "bad_leader" and why in s.message, (s.status, s.message)
        t.publish_raw(b"\x07\x00")
        s = settle(t, 0.2)[-1]
        assert s.status == "bad_leader" and "malformed leader message" in s.message
        from kinecorr_client.teleop import leader_message

        t.publish_raw(leader_message(99, HOME, version=7))
        s = settle(t, 0.3)[-1]
        assert "version 7" in s.message
        assert np.abs(s.q - held).max() < 0.05, "bad input holds the follower where it was"
        # A valid leader again, then silence: stale after 0.1 s, and still.
        s = drive(t, HOME, 0.3)
        assert s.status == "following"
        states = settle(t, 1.0)
        assert states[-1].status == "stale"
        assert np.abs(states[-1].qd).max() < 0.05 and np.abs(states[-1].q - states[-20].q).max() < 1e-3
    assert proc.poll() is None, "the follower keeps running"


def test_the_scripted_leader_keeps_limits_and_clears_the_obstacle(kinecorr_bin, tmp_path):
    port = free_port()
    out = subprocess.run(
        [kinecorr_bin, "teleop", "--leader", "scripted:pick_place", "--simulate", "--listen", f"tcp/127.0.0.1:{port}", "--report", str(tmp_path / "r.json")],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["leader_messages"] > 1000 and r["bad_leader_messages"] == 0 and r["cycles"] > 5000
    m = r["tracking"]
    assert m["joint_margin_min"] > 0 and m["speed_margin_min"] > 0 and m["clamped"] == 0, m
    assert m["obstacle_distance_min"] > 0 and m["self_distance_min"] > 0, m
    # Measured with the URDF's own collision shapes, not the RMPs' spheres.
    assert r["urdf_obstacle_distance_min"] > 0 and r["urdf_self_distance_min"] > 0, r["urdf_obstacle_distance_min"]
    assert r["trace"]["tool_error"][-1] < 0.05, "the follower rejoins the leader at home"
    # A simulated UR10e (rapier, fixed base, PD on the commands) tracks them: the commands are
    # trackable by a real arm model, not only by the integrator.
    assert r["sim_tracking_error_max"] < 0.1 and r["sim_tracking_error_mean"] < 0.03, (r["sim_tracking_error_max"], r["sim_tracking_error_mean"])


def test_bad_teleop_arguments_are_clear_errors(run, tmp_path):
    out = run("teleop", "--leader", "scripted:dance")
    assert out.returncode == 1 and "expected one of reach, circle, pick_place, overreach" in out.stderr
    bad = tmp_path / "t.toml"
    bad.write_text("[rmp.correspondence]\nkpp = 1\n")
    out = run("teleop", "--config", str(bad))
    assert out.returncode == 1 and "unknown field `kpp`" in out.stderr
    bad.write_text('follower = "builtin:kuka"\n')
    out = run("teleop", "--config", str(bad))
    assert out.returncode == 1 and "no built-in robot" in out.stderr
    bad.write_text(f'follower = "{tmp_path / "missing.urdf"}"\n')
    out = run("teleop", "--config", str(bad))
    assert out.returncode == 1 and "missing.urdf" in out.stderr
    # A robot whose graph is not an arm (H1, with its home pose of the right length).
    bad.write_text('follower = "builtin:h1"\n[calibration]\nfollower_home = [' + ", ".join(["0.0"] * 19) + "]\n")
    out = run("teleop", "--config", str(bad))
    assert out.returncode == 1 and "not a serial arm" in out.stderr, out.stderr
