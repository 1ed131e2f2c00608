"""Faults a training run survives: a server SIGKILLed and restarted (the vector env reopens its
session within the grace period, the envs restart from reset and are reported as time-outs),
a server that does not come back (a clear error; the trainer saves a checkpoint to resume from),
and a server behind a router that dies while another has room (its envs move there) or has none
(a clear error naming it). Real servers, a real router, real Zenoh sessions on loopback."""

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from conftest import ROOT
from kinecorr_client import LocalRouter, LocalServer, Session, discover
from kinecorr_client.envs import RemoteVecEnv, ServerLost
from kinecorr_client.server import free_port


def kill(server):
    os.kill(server.proc.pid, signal.SIGKILL)
    server.proc.wait()


def test_a_killed_server_that_comes_back_gets_its_envs_again_as_time_outs(kinecorr_bin):
    port = free_port()
    first = LocalServer(port=port)
    vec = RemoteVecEnv(3, endpoint=first.endpoint, seed=3, reconnect_s=60)
    fresh = vec._last_obs.copy()
    zeros = np.zeros((3, 19), np.float32)
    for _ in range(3):
        last, *_ = vec.step(zeros)
    kill(first)
    # The step waits for the server in a worker thread; the test restarts it from this one (a
    # LocalServer dies with the thread that started it).
    with ThreadPoolExecutor(1) as pool:
        stepped = pool.submit(vec.step, zeros)
        time.sleep(1.0)
        back = [LocalServer(port=port)]
        result = stepped.result(timeout=60)
    try:
        obs, reward, terminated, truncated, info = result
        # Every env restarted from reset with its first seed: a time-out, not a failure.
        assert truncated.all() and not terminated.any() and info["reconnected"].all()
        assert np.array_equal(obs, fresh) and np.array_equal(info["final_obs"], last) and (reward == 0).all()
        obs, _, _, _, info = vec.step(zeros)
        assert not info["reconnected"].any() and not np.array_equal(obs, fresh)
        assert "session opened" in back[0].log_tail(20000)
    finally:
        vec.close()
        for s in back:
            s.close()


def test_a_server_that_does_not_come_back_is_a_clear_error(kinecorr_bin):
    server = LocalServer()
    vec = RemoteVecEnv(2, endpoint=server.endpoint, reconnect_s=2.0)
    zeros = np.zeros((2, 19), np.float32)
    vec.step(zeros)
    kill(server)
    start = time.monotonic()
    with pytest.raises(ServerLost, match=rf"kinecorr at {server.endpoint} stopped answering and no server took its 2 envs back within 2 s"):
        vec.step(zeros)
    assert time.monotonic() - start < 30
    vec.close()


def test_the_trainer_saves_a_checkpoint_to_resume_from_when_its_server_is_lost(tmp_path, kinecorr_bin):
    server = LocalServer()
    cfg = tmp_path / "lost.toml"
    cfg.write_text(f'[env]\nnum_envs = 2\nendpoints = ["{server.endpoint}"]\nreconnect_s = 1.0\n[runner]\nmax_iterations = 100000\n')
    train = subprocess.Popen(
        [sys.executable, "-m", "kinecorr_training.train", "--config", str(cfg), "--log-dir", str(tmp_path / "run")],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while not list((tmp_path / "run").glob("events.out.tfevents.*")) and time.monotonic() < deadline and train.poll() is None:
        time.sleep(0.5)
    time.sleep(3.0)  # a few iterations in
    kill(server)
    out, err = train.communicate(timeout=120)
    assert train.returncode != 0, out[-2000:]
    assert "training stopped at iteration" in err and "stopped answering" in err, err[-2000:]
    saved = err.split("--resume ")[1].split()[0]
    # The saved checkpoint resumes (on a local server this time).
    resumed = subprocess.run(
        [
            sys.executable,
            "-m",
            "kinecorr_training.train",
            "--resume",
            saved,
            "--iterations",
            "1",
            "--num-envs",
            "2",
            "--no-eval",
            "--log-dir",
            str(tmp_path / "resumed"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert resumed.returncode == 0, resumed.stderr[-2000:]


def test_the_envs_of_a_dead_server_behind_a_router_move_to_one_with_room(kinecorr_bin):
    with LocalRouter() as router:
        a = LocalServer("--id", "a", "--connect", router.endpoint)
        with LocalServer("--id", "b", "--connect", router.endpoint) as b:
            deadline = time.monotonic() + 10
            while len(discover(router.endpoint)) < 2 and time.monotonic() < deadline:
                time.sleep(0.2)
            vec = RemoteVecEnv(4, endpoint=router.endpoint, servers="discover", seed=5, reconnect_s=30)
            zeros = np.zeros((4, 19), np.float32)
            try:
                vec.step(zeros)
                kill(a)
                _, _, _, truncated, info = vec.step(zeros)
                # a's two envs moved to b and restarted; b's own two went on.
                assert info["reconnected"].tolist() == [True, True, False, False] and truncated[:2].all()
                assert vec._remotes[0].server_id == "b"
                assert b.log_tail(20000).count("session opened") == 2
                vec.step(zeros)
            finally:
                vec.close()
                a.close()


def test_with_no_room_on_the_survivors_the_move_fails_naming_them(kinecorr_bin):
    with LocalRouter() as router:
        a = LocalServer("--id", "a", "--connect", router.endpoint)
        with LocalServer("--id", "b", "--connect", router.endpoint, "--max-sessions", "1") as b:
            deadline = time.monotonic() + 10
            while len(discover(router.endpoint)) < 2 and time.monotonic() < deadline:
                time.sleep(0.2)
            vec = RemoteVecEnv(4, endpoint=router.endpoint, servers="discover", reconnect_s=30, no_room="fail")
            try:
                kill(a)
                with pytest.raises(ServerLost, match="a at .* was lost and no other server has room for its 2 envs .*b:"):
                    vec.step(np.zeros((4, 19), np.float32))
            finally:
                vec.close()
                a.close()
                assert b.proc.poll() is None


def test_a_client_killed_mid_request_leaves_nothing_behind(kinecorr_bin):
    """SIGKILLed while its 64-env steps are in flight: the server answers into the void, frees
    the session through the client's liveliness token, and serves a new client in its slot."""
    with LocalServer("--max-sessions", "1", "--lease-s", "600") as server:
        code = (
            "import numpy as np; from kinecorr_client import Session\n"
            f"s = Session({server.endpoint!r}, 64)\nprint('stepping', flush=True)\n"
            "while True: s.step(np.zeros((64, s.action_size), np.float32))\n"
        )
        for _ in range(3):
            child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
            assert child.stdout.readline().strip() == "stepping"
            time.sleep(0.3)
            os.kill(child.pid, signal.SIGKILL)
            child.wait()
            deadline = time.monotonic() + 10
            while True:  # the one slot is free again well before the 600 s lease
                try:
                    Session(server.endpoint, 1).close()
                    break
                except Exception:  # noqa: BLE001 (CAPACITY until the token's loss is seen)
                    assert time.monotonic() < deadline, server.log_tail()
                    time.sleep(0.2)
        assert server.proc.poll() is None and "its client is gone: session freed" in server.log_tail(50000)


def test_servers_come_back_through_a_restarted_router(kinecorr_bin):
    port = free_port()
    router = LocalRouter(port=port)
    with LocalServer("--id", "a", "--connect", router.endpoint) as a:
        deadline = time.monotonic() + 10
        while not discover(router.endpoint) and time.monotonic() < deadline:
            time.sleep(0.2)
        kill(router)
        router = LocalRouter(port=port)
        try:
            deadline = time.monotonic() + 30
            while not discover(router.endpoint, timeout=1.0):
                assert time.monotonic() < deadline, "the server did not reconnect to the restarted router"
            vec = RemoteVecEnv(2, endpoint=router.endpoint, servers="discover")
            vec.step(np.zeros((2, 19), np.float32))
            vec.close()
            assert a.proc.poll() is None
        finally:
            router.close()
