"""Remote batched stepping through `kinecorr serve` against the same envs stepped in-process, for
1, 16, 64 and 256 envs per request, plus the per-request overhead; gymnasium's AsyncVectorEnv
overhead (no-op envs with H1-sized spaces, shared memory) is the anchor, measured in the same run.

With `--rust-client BENCH_TRANSPORT_BIN`, the same bare round trip and one-env step from a Rust
Zenoh client (no Python binding), against the same server: the hops of the overhead.

Usage: bench.py KINECORR_BIN BENCH_SIM_BIN MOTION_DIR [--sizes 1 16 64 256] [--rust-client BIN]
"""

import argparse
import json
import statistics
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

sys.path.insert(0, "client_py")
from kinecorr_client import KinecorrError, LocalServer, Session  # noqa: E402


class NoOp(gym.Env):
    observation_space = gym.spaces.Box(-np.inf, np.inf, (159,), np.float32)
    action_space = gym.spaces.Box(-5, 5, (19,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(159, np.float32), {}

    def step(self, action):
        return np.zeros(159, np.float32), 0.0, False, False, {}


def median_us(fn, reps: int) -> float:
    """Median wall time of `fn()` over `reps` calls, microseconds."""
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e6 * statistics.median(times)


def async_overhead_us(workers=2, steps=2000):
    v = gym.vector.AsyncVectorEnv([NoOp for _ in range(workers)], shared_memory=True)
    v.reset()
    a = np.zeros((workers, 19), np.float32)
    us = median_us(lambda: v.step(a), steps)
    v.close()
    return us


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
    import os

    os.environ["KINECORR_BIN"] = args.kinecorr
    rows = []
    with LocalServer() as server:
        # The floor: a request the server answers without any work (an undecodable one gets an
        # error reply), through the same client path.
        s = Session(server.endpoint, 1, seed=0)
        bare = median_us(lambda: undecodable(s), 3000)
        s.close()
        for n in args.sizes:
            steps = max(100, 4000 // n)  # enough for a stable median on a noisy machine
            s = Session(server.endpoint, n, seed=0)
            zero = np.zeros((n, 19), np.float32)
            for _ in range(3):
                s.step(zero)
            remote = median_us(lambda s=s, zero=zero: s.step(zero), steps)
            s.close()
            local = json.loads(
                subprocess.run([args.bench_sim, args.motion_dir, "inprocess", str(n), str(steps)], capture_output=True, text=True, check=True).stdout
            )["median_step_us"]
            rows.append((n, remote, local))
        rust = None
        if args.rust_client:
            rust = json.loads(subprocess.run([args.rust_client, server.endpoint, "3000"], capture_output=True, text=True, check=True).stdout)
    anchor = async_overhead_us()
    print(f"gymnasium AsyncVectorEnv overhead (2 no-op workers, H1-sized spaces): {anchor:.0f} us per vector step")
    print(f"bare round trip (a request answered with no work, same client path): {bare:.0f} us ({bare / anchor:.2f}x AsyncVectorEnv)")
    print(
        "| envs per request | remote step (us) | in-process step (us) | remote throughput / in-process | overhead per request (us) | overhead / AsyncVectorEnv |"
    )
    print("|---|---|---|---|---|---|")
    for n, remote, local in rows:
        print(f"| {n} | {remote:.0f} | {local:.0f} | {100 * local / remote:.1f}% | {remote - local:.0f} | {(remote - local) / anchor:.2f}x |")
    if rust is not None:
        one = next((remote for n, remote, _ in rows if n == 1), float("nan"))
        print(
            f"Rust Zenoh client, same server: bare round trip {rust['bare_round_trip_us']:.0f} us ({rust['bare_round_trip_us'] / anchor:.2f}x), "
            f"one-env step {rust['one_env_step_us']:.0f} us; the Python client adds {bare - rust['bare_round_trip_us']:.0f} us to a bare round trip "
            f"and {one - rust['one_env_step_us']:.0f} us to a one-env step"
        )


if __name__ == "__main__":
    main()
