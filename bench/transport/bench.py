"""Remote batched stepping through `kinecorr serve` against the same envs stepped in-process, for
1, 16, 64 and 256 envs per request, plus the per-request overhead; gymnasium's AsyncVectorEnv
overhead (no-op envs with H1-sized spaces, shared memory) is the anchor, measured in the same run.

With `--rust-client BENCH_TRANSPORT_BIN`, the same bare round trip and one-env step from a Rust
Zenoh client (no Python binding), against the same server: the hops of the overhead; and the
same from both ends on Zenoh's default runtime (a second server), alternating, against Kinecorr's
one-receiving-thread runtime. The floor under all of it: a TCP round trip of the same byte
counts between two Python processes on this machine, no Zenoh.

Usage: bench.py KINECORR_BIN BENCH_SIM_BIN MOTION_DIR [--sizes 1 16 64 256] [--rust-client BIN]
"""

import argparse
import json
import multiprocessing
import os
import socket
import statistics
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

sys.path.insert(0, "client_py")
from kinecorr_client import KinecorrError, LocalServer, Session, protocol  # noqa: E402


class NoOp(gym.Env):
    observation_space = gym.spaces.Box(-np.inf, np.inf, (159,), np.float32)
    action_space = gym.spaces.Box(-5, 5, (19,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(159, np.float32), {}

    def step(self, action):
        return np.zeros(159, np.float32), 0.0, False, False, {}


def median_us(fn, reps: int) -> float:
    """Median wall time of `fn()` over `reps` calls, microseconds."""
    return statistics.median(timed(fn)(reps))


def async_vector_env(workers=2):
    v = gym.vector.AsyncVectorEnv([NoOp for _ in range(workers)], shared_memory=True)
    v.reset()
    a = np.zeros((workers, 19), np.float32)
    return v, lambda: v.step(a)


def timed(fn):
    """A block runner for `alternating_medians_us`: calls `fn` n times, timing each call (us)."""

    def run(n: int) -> list:
        times = []
        for _ in range(n):
            t = time.perf_counter()
            fn()
            times.append(1e6 * (time.perf_counter() - t))
        return times

    return run


def alternating_medians_us(runners: dict, blocks: int = 20, block: int = 100) -> dict:
    """Median of each runner's times (us; a runner runs a block of n calls and returns their
    times), in alternating blocks of `block`: this machine's speed drifts by tens of percent
    within a minute, and a ratio of two figures timed a minute apart measured that drift."""
    times = {k: [] for k in runners}
    for _ in range(blocks):
        for k, run in runners.items():
            times[k].extend(run(block))
    return {k: statistics.median(v) for k, v in times.items()}


# Zenoh's own defaults, spelled out (unset fields keep theirs): what `ZENOH_RUNTIME` gives when
# Kinecorr does not set it.
ZENOH_DEFAULT_RUNTIME = "(rx: (worker_threads: 2))"


def _echo(listener: socket.socket, reply_bytes: int) -> None:
    conn, _ = listener.accept()
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    while conn.recv(1 << 16):
        conn.sendall(b"r" * reply_bytes)


def socket_round_trip_us(request_bytes: int, reply_bytes: int, reps: int = 3000) -> float:
    """Median TCP round trip on loopback between this process and a child echoing `reply_bytes`
    for each request: what the kernel costs, the floor under any transport here."""
    listener = socket.create_server(("127.0.0.1", 0))
    child = multiprocessing.get_context("fork").Process(target=_echo, args=(listener, reply_bytes), daemon=True)
    child.start()
    conn = socket.create_connection(listener.getsockname())
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    request = b"q" * request_bytes

    def round_trip():
        conn.sendall(request)
        got = 0
        while got < reply_bytes:
            got += len(conn.recv(1 << 16))

    for _ in range(100):
        round_trip()
    us = median_us(round_trip, reps)
    conn.close()
    child.join(5)
    listener.close()
    return us


def rust_round_trips(bin_path: str, endpoints: dict, blocks: int = 6, requests: int = 500) -> dict:
    """The Rust client's medians per runtime ({label: (endpoint, ZENOH_RUNTIME)}), blocks of
    `requests` alternating between the labels so that this machine's drift hits both alike."""
    got = {label: {"bare_round_trip_us": [], "one_env_step_us": []} for label in endpoints}
    for _ in range(blocks):
        for label, (endpoint, runtime) in endpoints.items():
            env = dict(os.environ, ZENOH_RUNTIME=runtime)
            out = json.loads(subprocess.run([bin_path, endpoint, str(requests)], capture_output=True, text=True, check=True, env=env).stdout)
            for k in got[label]:
                got[label][k].append(out[k])
    return {label: {k: statistics.median(v) for k, v in figures.items()} for label, figures in got.items()}


def undecodable(session) -> None:
    try:
        session.request(session.key, b"\xff\xff\xff\xff")
    except KinecorrError:
        pass


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("kinecorr")
    ap.add_argument("bench_sim")
    ap.add_argument("motion_dir")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 16, 64, 256])
    ap.add_argument("--rust-client", help="bench-transport: the round trips from a Rust Zenoh client")
    args = ap.parse_args()

    os.environ["KINECORR_BIN"] = args.kinecorr
    rows = []
    vec, vec_step = async_vector_env()
    with LocalServer() as server:
        # The floor: a request the server answers without any work (an undecodable one gets an
        # error reply), through the same client path; it, the one-env step, the in-process
        # one-env step and the anchor are timed in alternating blocks.
        s = Session(server.endpoint, 1, seed=0)
        zero = np.zeros((1, 19), np.float32)
        for _ in range(50):
            s.step(zero)
        # The in-process one-env step too, in a child that steps a block when asked.
        sim = subprocess.Popen([args.bench_sim, args.motion_dir, "inprocess", "1", "0"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

        def local_block(n: int) -> list:
            sim.stdin.write(f"{n}\n")
            sim.stdin.flush()
            return json.loads(sim.stdout.readline())

        one = alternating_medians_us(
            {"bare": timed(lambda: undecodable(s)), "step": timed(lambda: s.step(zero)), "anchor": timed(vec_step), "local": local_block}
        )
        bare, anchor, local_one = one["bare"], one["anchor"], one["local"]
        sim.stdin.close()
        sim.wait()
        s.close()
        vec.close()
        for n in args.sizes:
            if n == 1:
                rows.append((1, one["step"], local_one))
                continue
            # The remote and the in-process n-env steps in alternating blocks too (before
            # 2026-12-18 they were timed one after the other, and a ratio over 100% only said
            # how far the machine had drifted between them).
            s = Session(server.endpoint, n, seed=0)
            zero = np.zeros((n, 19), np.float32)
            for _ in range(3):
                s.step(zero)
            sim = subprocess.Popen([args.bench_sim, args.motion_dir, "inprocess", str(n), "0"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

            def local_n(k: int, sim=sim) -> list:
                sim.stdin.write(f"{k}\n")
                sim.stdin.flush()
                return json.loads(sim.stdout.readline())

            both = alternating_medians_us({"remote": timed(lambda s=s, zero=zero: s.step(zero)), "local": local_n}, blocks=10, block=max(5, 400 // n))
            sim.stdin.close()
            sim.wait()
            s.close()
            rows.append((n, both["remote"], both["local"]))
        rust = None
        if args.rust_client:
            # A second server on Zenoh's default runtime (this process's Zenoh is already up
            # on Kinecorr's, so only the child sees the variable).
            os.environ["ZENOH_RUNTIME"] = ZENOH_DEFAULT_RUNTIME
            try:
                default_server = LocalServer()
            finally:
                os.environ.pop("ZENOH_RUNTIME")
            from kinecorr_client.client import LOW_LATENCY_RUNTIME

            with default_server:
                rust = rust_round_trips(
                    args.rust_client,
                    {"kinecorr": (server.endpoint, LOW_LATENCY_RUNTIME), "zenoh default": (default_server.endpoint, ZENOH_DEFAULT_RUNTIME)},
                )
    # The bytes of a one-env H1 step: its request and its reply (141 observations, 5 terms).
    floor = socket_round_trip_us(len(protocol.step_request(1, 1, np.zeros(19))), protocol.SteppedLayout(1, 141, 5).size)
    print(f"gymnasium AsyncVectorEnv overhead (2 no-op workers, H1-sized spaces, timed alternating with the one-env steps): {anchor:.0f} us per vector step")
    print(f"bare round trip (a request answered with no work, same client path): {bare:.0f} us ({bare / anchor:.2f}x AsyncVectorEnv)")
    print(
        "| envs per request | remote step (us) | in-process step (us) | remote throughput / in-process | overhead per request (us) | overhead / AsyncVectorEnv |"
    )
    print("|---|---|---|---|---|---|")
    for n, remote, local in rows:
        print(f"| {n} | {remote:.0f} | {local:.0f} | {100 * local / remote:.1f}% | {remote - local:.0f} | {(remote - local) / anchor:.2f}x |")
    print(f"kernel floor: a TCP round trip of a one-env step's byte counts between two processes, no Zenoh: {floor:.0f} us ({floor / anchor:.2f}x)")
    if rust is not None:
        one = next((remote for n, remote, _ in rows if n == 1), float("nan"))
        ours, zdef = rust["kinecorr"], rust["zenoh default"]
        print(
            f"Rust Zenoh client, same server: bare round trip {ours['bare_round_trip_us']:.0f} us ({ours['bare_round_trip_us'] / anchor:.2f}x), "
            f"one-env step {ours['one_env_step_us']:.0f} us; the Python client adds {bare - ours['bare_round_trip_us']:.0f} us to a bare round trip "
            f"and {one - ours['one_env_step_us']:.0f} us to a one-env step"
        )
        print(
            f"Zenoh's default runtime at both ends (Rust client, alternating blocks): bare round trip {zdef['bare_round_trip_us']:.0f} us, "
            f"one-env step {zdef['one_env_step_us']:.0f} us; Kinecorr's runtime / default: "
            f"{ours['bare_round_trip_us'] / zdef['bare_round_trip_us']:.2f}x and {ours['one_env_step_us'] / zdef['one_env_step_us']:.2f}x"
        )


if __name__ == "__main__":
    main()
