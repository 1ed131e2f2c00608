"""What mutual TLS costs a one-env step: the round trip of `Session.step` on one env over plain TCP
(the anchor) and over mutual TLS, same server binary, same run, loopback; certificates made as
tests/test_tls.py makes them. Usage: python bench/transport/tls.py [BLOCKS of 100 steps, default 20] (bash
bench/transport/tls.sh builds the binary and sets the environment)."""

import pathlib
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tests"))
import test_tls  # noqa: E402 (the certificate helpers of the TLS tests)

from kinecorr_client import LocalServer, Session  # noqa: E402


def main() -> None:
    blocks = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    with tempfile.TemporaryDirectory() as tmp:
        d = pathlib.Path(tmp)
        ca = test_tls._ca(d, "ca")
        test_tls._leaf(d, "server", ca, server=True)
        test_tls._leaf(d, "client", ca, server=False)
        with LocalServer() as plain, LocalServer(tls=test_tls.tls(d, "server")) as secure:
            sessions = {"tcp": Session(plain.endpoint, 1, seed=0), "tls": Session(secure.endpoint, 1, seed=0, tls=test_tls.tls(d, "client"))}
            action = np.zeros((1, sessions["tcp"].action_size), np.float32)
            times = {name: [] for name in sessions}
            # Blocks of 100 steps, alternating, so both see the same machine load; the median of
            # the per-step times, since this 2-core machine's noise is larger than the effect.
            for block in range(blocks + 1):
                for name, session in sessions.items():
                    for _ in range(100):
                        start = time.perf_counter()
                        session.step(action)
                        if block:  # block 0 warms up
                            times[name].append(time.perf_counter() - start)
            for session in sessions.values():
                session.close()
    tcp, tls = (1e6 * float(np.median(times[n])) for n in ("tcp", "tls"))
    p90 = {n: 1e6 * float(np.percentile(times[n], 90)) for n in times}
    print(f"one-env step round trip, median of {len(times['tcp'])}: plain TCP {tcp:.0f} us (anchor), mutual TLS {tls:.0f} us: {tls / tcp:.2f}x")
    print(f"90th percentile: plain TCP {p90['tcp']:.0f} us, mutual TLS {p90['tls']:.0f} us: {p90['tls'] / p90['tcp']:.2f}x")


if __name__ == "__main__":
    main()
