"""`kinecorr serve` and the Python client end to end: the real server binary on a free loopback
port, real Zenoh sessions, Gymnasium's checker, and every bad input of the protocol."""

import os
import subprocess
import sys
import threading
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from conftest import ROOT
from kinecorr_client import KinecorrError, LocalServer, Session, protocol  # noqa: E402


@pytest.fixture(scope="module")
def server(kinecorr_bin):
    with LocalServer("--max-sessions", "4", "--lease-s", "2", cwd=str(ROOT)) as s:
        yield s


def test_gym_make_runs_an_episode_through_the_server(server):
    env = gym.make("kinecorr/H1Imitation-v0", endpoint=server.endpoint)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (141,) and obs.dtype == np.float32
    for _ in range(20):
        obs, reward, terminated, truncated, info = env.step(np.zeros(19, np.float32))
        assert 0.0 < reward <= 1.0
        assert set(info["terms"]) == {"correspondence", "alive", "action_rate", "torque", "joint_limit"}
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()


def test_the_module_id_form_and_check_env(server):
    env = gym.make("kinecorr_client:kinecorr/H1Imitation-v0", endpoint=server.endpoint)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_the_vector_env_steps_all_envs_in_one_request(server):
    v = gym.make_vec("kinecorr/H1Imitation-v0", num_envs=4, vectorization_mode="vector_entry_point", endpoint=server.endpoint)
    obs, _ = v.reset(seed=2)
    assert obs.shape == (4, 141)
    obs, reward, terminated, truncated, info = v.step(np.zeros((4, 19), np.float32))
    assert reward.shape == (4,) and terminated.dtype == bool and info["terms"].shape == (4, 5)
    assert info["termination"].shape == (4,) and ((info["phase"] >= 0) & (info["phase"] < 1)).all()
    assert v.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    v.close()


def test_replies_bigger_than_zenohs_send_queue_get_through(server):
    # 256 envs: Opened and Stepped carry two 144 KB observation arrays, many Zenoh batches. The
    # server's reply is pushed from Zenoh's receiving thread; on a runtime whose transmitter
    # shares that thread it waited for itself and Zenoh closed the transport.
    s = Session(server.endpoint, 256, seed=1)
    assert s.first_observation.shape == (256, 141)
    out = s.step(np.zeros((256, 19), np.float32))
    assert out["observation"].shape == (256, 141) and np.isfinite(out["observation"]).all()
    s.close()


def test_a_first_open_of_a_new_configuration_does_not_stall_the_other_clients(server):
    # A new control rate needs its own reference, built on the first Open (hundreds of ms): on a
    # thread of its own, so the server's one Zenoh receiving thread serves the stepping client.
    a = Session(server.endpoint, 1, seed=1)
    zero, stamps, stop = np.zeros((1, 19), np.float32), [], threading.Event()

    def stepping():
        while not stop.is_set():
            a.step(zero)
            stamps.append(time.perf_counter())

    t = threading.Thread(target=stepping)
    t.start()
    time.sleep(0.3)
    t0 = time.perf_counter()
    b = Session(server.endpoint, 1, seed=2, task_overrides="[physics]\ndt = 0.0213\n")
    t1 = time.perf_counter()
    stop.set()
    t.join()
    b.close()
    a.close()
    during = [t0] + [x for x in stamps if t0 < x < t1] + [t1]
    longest = float(np.diff(during).max())
    assert t1 - t0 > 0.1, f"the Open took {t1 - t0:.3f} s: no reference was built"
    assert longest < (t1 - t0) / 3, f"the stepping client waited {longest:.3f} s of the {t1 - t0:.3f} s Open"


def test_the_same_seed_gives_the_same_observation_bytes(server):
    def run():
        s = Session(server.endpoint, 2, seed=11)
        frames = [s.first_observation.tobytes()]
        for k in range(10):
            frames.append(s.step(np.full((2, 19), 0.1 * np.sin(k), np.float32))["observation"].tobytes())
        s.close()
        return frames

    assert run() == run()


def test_final_observations_come_for_the_finished_envs_alone_and_are_their_last_states(server):
    # Two sessions with one seed and one reset of env 0: in the short one, envs 1 and 2 reach
    # the end of their episode at the third step and env 0 (reset after the first) does not;
    # their final observations are the long session's observations at that step.
    short = Session(server.endpoint, 3, seed=5, task_overrides="episode_length_s = 0.06\n")
    long = Session(server.endpoint, 3, seed=5)
    try:
        acts = [np.full((3, 19), 0.05 * k, np.float32) for k in range(3)]
        outs = []
        for s in (short, long):
            s.step(acts[0])
            s.reset([0])
            s.step(acts[1])
            outs.append(s.step(acts[2]))
        a, b = outs
        assert a["truncated"].tolist() == [False, True, True] and not a["terminated"].any()
        assert not (b["truncated"] | b["terminated"]).any()
        assert np.array_equal(a["final_observation"][1:], b["observation"][1:])
        assert not a["final_observation"][0].any(), "no row where no episode ended"
        assert not np.array_equal(a["observation"][1:], b["observation"][1:]), "the short session's envs were reset"
        # On the wire, rows for the finished envs only: at the next step env 0's new episode
        # (reset after the first step) reaches its end, and its row alone travels.
        raw = short._ask(short.key, protocol.step_request(short.id, short.client, acts[0]))
        row = 4 + 4 * short.observation_size
        assert len(raw) == short._stepped.size + row and short._stepped.decode(raw)["final_envs"].tolist() == [0]
    finally:
        short.close()
        long.close()


def test_inspect_reports_the_world_state_that_the_reward_saw(server):
    s = Session(server.endpoint, 3, seed=4, task_overrides='action_offset = "reference"')
    first = s.inspect()
    assert first["envs"].tolist() == [0, 1, 2] and first["steps"].tolist() == [0, 0, 0]
    assert first["base"].shape == (3, 7) and first["q"].shape == (3, 19)
    assert np.allclose(np.linalg.norm(first["base"][:, 3:], axis=1), 1.0, atol=1e-5), "unit quaternions"
    # The robot starts on the reference: its base where the retargeted reference's is.
    assert np.allclose(first["base"][:, :3], first["reference_base"], atol=1e-4)
    assert first["pairs"].shape == (12, 2) and first["robot_edges"].shape[1] == 2
    assert first["robot_nodes"].shape[0] == 3 and first["reference_nodes"].shape[2] == 3
    out = s.step(np.zeros((3, 19), np.float32))
    now = s.inspect([2, 0])
    assert now["envs"].tolist() == [2, 0] and now["steps"].tolist() == [1, 1]
    assert (now["frame"] == first["frame"][[2, 0]] + 1).all()
    # d_C of the inspected state is the one in the reward: exp(-d_C / sigma), sigma = 2.
    assert np.allclose(np.exp(-now["d_c"] / 2.0), out["terms"][[2, 0], 0], rtol=1e-5)
    # The robot moved with the reference's velocity (forward, +X).
    assert (now["base"][:, 0] > first["base"][[2, 0], 0]).all()
    expect_error(s, protocol.inspect_request(s.id, s.client, [3]), 6, "env index 3 out of range")
    s.close()


def test_two_clients_are_isolated(server):
    a = Session(server.endpoint, 1, seed=5)
    b = Session(server.endpoint, 1, seed=5)
    for k in range(10):
        oa = a.step(np.zeros((1, 19), np.float32))["observation"]
        ob = b.step(np.full((1, 19), 3.0 if k % 2 else -3.0, np.float32))["observation"]
    assert not np.array_equal(oa, ob)
    # b's wild actions did not touch a: a fresh session with a's seed and actions matches it.
    c = Session(server.endpoint, 1, seed=5)
    for _ in range(10):
        oc = c.step(np.zeros((1, 19), np.float32))["observation"]
    assert np.array_equal(oa, oc)
    # Nobody steps another client's session.
    with pytest.raises(KinecorrError) as e:
        b.request(a.key, protocol.step_request(a.id, b.client, np.zeros((1, 19))))
    assert e.value.code == 5 and "belongs to another client" in e.value.message
    for s in (a, b, c):
        s.close()


def expect_error(session, payload, code, text, key=None):
    with pytest.raises(KinecorrError) as e:
        session.request(key or session.key, payload)
    assert e.value.code == code, e.value
    assert text in e.value.message, e.value.message


def test_bad_inputs_get_clear_errors_and_the_server_keeps_serving(server):
    s = Session(server.endpoint, 2, seed=3)
    expect_error(s, protocol.step_request(s.id, s.client, np.zeros(37)), 6, "expected 38 values (2 envs x 19), got 37")
    bad = np.zeros((2, 19), np.float32)
    bad[1, 4] = np.nan
    expect_error(s, protocol.step_request(s.id, s.client, bad), 6, "env 1 joint 4 is NaN")
    expect_error(s, protocol.step_request(999, s.client, np.zeros(38)), 4, "no session 999")
    expect_error(s, b"\xff\xff\xff\xff garbage", 1, "undecodable request")
    expect_error(
        s, protocol.open_request(1, 1, 0, version=99), 3, f"protocol version 99; this server speaks {protocol.PROTOCOL_VERSION}", key="kinecorr/kinecorr/open"
    )
    expect_error(s, protocol.open_request(1, 100000, 0), 7, "a session may have 1 to", key="kinecorr/kinecorr/open")
    expect_error(s, protocol.open_request(1, 1, 0, "[reward]\nsigma = -1\n"), 6, "reward.sigma", key="kinecorr/kinecorr/open")
    expect_error(s, protocol.reset_request(s.id, s.client, [7]), 6, "env index 7 out of range")
    with pytest.raises(ValueError, match="expected \\(2, 19\\)"):
        s.step(np.zeros((3, 19)))
    # After all that, the session still steps.
    out = s.step(np.zeros((2, 19), np.float32))
    assert out["observation"].shape == (2, 141)
    s.close()


def test_an_oversized_message_is_refused(kinecorr_bin):
    with LocalServer("--max-message-bytes", "1000", cwd=str(ROOT)) as small:
        s = Session(small.endpoint, 1)
        expect_error(s, protocol.step_request(s.id, s.client, np.zeros(5000)), 2, "limit is 1000")
        assert s.step(np.zeros((1, 19), np.float32))["reward"].shape == (1,)
        s.close()


def test_a_reward_shaping_experiment_is_a_session_option(server):
    s = Session(server.endpoint, 1, seed=1, task_overrides="[reward.weights]\ncorrespondence = 0.0\nalive = 2.0\n")
    out = s.step(np.zeros((1, 19), np.float32))
    assert out["reward"][0] == pytest.approx(2.0)
    s.close()


def _holder(endpoint):
    """A child process that opens a session and then sits idle, its Zenoh session alive."""
    code = f"from kinecorr_client import Session; s = Session({endpoint!r}, 1); print(s.id, flush=True); import time; time.sleep(60)"
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip()
    return child


def test_an_idle_clients_session_is_freed_after_its_lease(kinecorr_bin):
    with LocalServer("--max-sessions", "1", "--lease-s", "1", cwd=str(ROOT)) as one:
        child = _holder(one.endpoint)
        with pytest.raises(KinecorrError) as e:
            Session(one.endpoint, 1)
        assert e.value.code == 7  # the only slot is taken
        time.sleep(2.5)
        s = Session(one.endpoint, 1)  # the idle client is still there, but its lease ran out
        s.close()
        child.kill()
        child.wait()


def test_a_killed_clients_session_is_freed_at_once(kinecorr_bin):
    # A 60 s lease: only the client's vanished liveliness token can free the slot this fast.
    with LocalServer("--max-sessions", "1", "--lease-s", "60", cwd=str(ROOT)) as one:
        child = _holder(one.endpoint)
        with pytest.raises(KinecorrError):
            Session(one.endpoint, 1)
        child.kill()
        child.wait()
        deadline, s = time.monotonic() + 5.0, None
        while s is None and time.monotonic() < deadline:
            try:
                s = Session(one.endpoint, 1)
            except KinecorrError as e:
                assert e.code == 7
                time.sleep(0.2)
        assert s is not None, "the killed client's session still holds the slot"
        s.close()


def test_leases_expire_while_another_client_keeps_the_server_busy(kinecorr_bin):
    import threading

    with LocalServer("--max-sessions", "2", "--lease-s", "1", cwd=str(ROOT)) as two:
        busy = Session(two.endpoint, 1)
        idle = _holder(two.endpoint)  # alive (its token too) but sends nothing: only the lease frees it
        stop = threading.Event()

        def keep_stepping():
            zero = np.zeros((1, 19), np.float32)
            while not stop.is_set():
                busy.step(zero)

        worker = threading.Thread(target=keep_stepping)
        worker.start()
        try:
            with pytest.raises(KinecorrError) as e:
                Session(two.endpoint, 1)
            assert e.value.code == 7
            time.sleep(2.5)
            Session(two.endpoint, 1).close()  # the idle client's slot was freed under load
        finally:
            stop.set()
            worker.join()
            idle.kill()
            idle.wait()
        busy.close()


def test_a_killed_trainer_leaves_no_local_server_behind(kinecorr_bin):
    code = "from kinecorr_client import LocalServer; s = LocalServer(); print(s.proc.pid, flush=True); import time; time.sleep(60)"
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    pid = int(child.stdout.readline())
    child.kill()
    child.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        # A zombie until its parent (init here) reaps it: check its state too.
        try:
            if open(f"/proc/{pid}/stat").read().split()[2] == "Z":
                break
        except FileNotFoundError:
            break
        time.sleep(0.1)
    else:
        os.kill(pid, 9)
        pytest.fail("the local server outlived the process that started it")


def test_without_an_endpoint_the_client_starts_and_stops_a_local_server(kinecorr_bin):
    env = gym.make("kinecorr/H1Imitation-v0", server_args=())
    proc = env.unwrapped._remote.server.proc
    env.reset(seed=0)
    env.step(np.zeros(19, np.float32))
    env.close()
    assert proc.poll() is not None, "the local server stops on close"


def test_a_missing_binary_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("KINECORR_BIN", "/nonexistent/kinecorr")
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(FileNotFoundError, match="set KINECORR_BIN"):
        LocalServer()


def test_two_servers_feed_one_vector_env(server, kinecorr_bin):
    with LocalServer(cwd=str(ROOT)) as second:
        v = gym.make_vec("kinecorr/H1Imitation-v0", num_envs=5, vectorization_mode="vector_entry_point", endpoint=[server.endpoint, second.endpoint], seed=3)
        remotes = v.unwrapped._remotes if hasattr(v, "unwrapped") else v._remotes
        assert [r.session.num_envs for r in remotes] == [3, 2]
        assert [r.endpoint for r in remotes] == [server.endpoint, second.endpoint]
        obs, _ = v.reset()
        assert obs.shape == (5, 141)
        obs, reward, terminated, truncated, info = v.step(np.zeros((5, 19), np.float32))
        assert obs.shape == (5, 141) and reward.shape == (5,) and info["terms"].shape == (5, 5)
        v.close()
    # Env j keeps seed + j wherever it lives: envs 3 and 4 (second server) match a one-server batch.
    single = gym.make_vec("kinecorr/H1Imitation-v0", num_envs=5, vectorization_mode="vector_entry_point", endpoint=server.endpoint, seed=3)
    o1, _ = single.reset(seed=3)
    single.close()
    with LocalServer(cwd=str(ROOT)) as second:
        split = gym.make_vec(
            "kinecorr/H1Imitation-v0", num_envs=5, vectorization_mode="vector_entry_point", endpoint=[server.endpoint, second.endpoint], seed=3
        )
        o2, _ = split.reset(seed=3)
        split.close()
    assert np.array_equal(o1, o2)


def test_servers_behind_a_router_are_discovered_and_feed_one_vector_env(kinecorr_bin):
    from kinecorr_client import LocalRouter, discover

    with LocalRouter() as router:
        with (
            LocalServer("--id", "alpha", "--connect", router.endpoint, "--max-envs", "64", cwd=str(ROOT)),
            LocalServer("--id", "beta", "--connect", router.endpoint, "--max-sessions", "2", cwd=str(ROOT)),
        ):
            deadline = time.monotonic() + 10
            while (found := discover(router.endpoint)) != {"alpha": 8 * 64, "beta": 2 * 1024} and time.monotonic() < deadline:
                time.sleep(0.2)
            assert found == {"alpha": 8 * 64, "beta": 2 * 1024}, "each server's id and capacity at start"
            v = gym.make_vec(
                "kinecorr/H1Imitation-v0", num_envs=3, vectorization_mode="vector_entry_point", endpoint=router.endpoint, servers="discover", seed=3
            )
            remotes = v.unwrapped._remotes if hasattr(v, "unwrapped") else v._remotes
            assert [(r.server_id, r.session.num_envs) for r in remotes] == [("alpha", 2), ("beta", 1)]
            obs, reward, terminated, truncated, info = v.step(np.zeros((3, 19), np.float32))
            assert obs.shape == (3, 141) and np.isfinite(obs).all()
            v.close()
        with pytest.raises(ValueError, match="no Kinecorr server announced itself"):
            gym.make_vec("kinecorr/H1Imitation-v0", num_envs=2, vectorization_mode="vector_entry_point", endpoint=router.endpoint, servers="discover")


def test_a_server_id_that_is_not_one_key_chunk_is_refused(run):
    out = run("serve", "--id", "a/b")
    assert out.returncode == 1 and '--id "a/b": expected letters, digits' in out.stderr


def test_a_dead_server_raises_a_timeout_and_a_new_one_can_be_used(kinecorr_bin):
    from kinecorr_client import KinecorrTimeout

    first = LocalServer(cwd=str(ROOT))
    s = Session(first.endpoint, 1, timeout=2.0)
    s.step(np.zeros((1, 19), np.float32))
    first.close()
    with pytest.raises(KinecorrTimeout):
        s.step(np.zeros((1, 19), np.float32))
    s.zenoh.close()
    with LocalServer(cwd=str(ROOT)) as again:  # a restart: same Python process, new session
        t = Session(again.endpoint, 1)
        assert t.step(np.zeros((1, 19), np.float32))["reward"].shape == (1,)
        t.close()


def test_the_server_and_gym_make_work_from_any_folder(kinecorr_bin, tmp_path, monkeypatch):
    # The shipped task, retargeting settings and H1 are built into the binary.
    monkeypatch.chdir(tmp_path)
    env = gym.make("kinecorr/H1Imitation-v0")  # starts `kinecorr serve` in tmp_path
    obs, _ = env.reset(seed=3)
    assert obs.shape == (141,) and np.isfinite(obs).all()
    env.close()
    r = subprocess.run([kinecorr_bin, "serve", "--config", str(tmp_path / "missing.toml")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "missing.toml" in r.stderr


def test_rgb_array_frames_show_the_robot_and_follow_the_episode(server):
    env = gym.make("kinecorr/H1Imitation-v0", endpoint=server.endpoint, render_mode="rgb_array")
    env.reset(seed=5)
    first = env.render()
    assert first.shape == (360, 480, 3) and first.dtype == np.uint8
    assert (first < 128).any(axis=2).sum() > 200, "the bodies are drawn"
    for _ in range(10):
        env.step(np.zeros(19, np.float32))
    assert not np.array_equal(env.render(), first), "the frame follows the simulation"
    env.close()


def test_human_rendering_without_a_display_is_a_clear_error(server, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="needs a display"):
        gym.make("kinecorr/H1Imitation-v0", endpoint=server.endpoint, render_mode="human")
    with pytest.raises(ValueError, match="render_mode 'movie'"):
        gym.make("kinecorr/H1Imitation-v0", endpoint=server.endpoint, render_mode="movie")
