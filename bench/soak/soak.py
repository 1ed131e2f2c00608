"""The soak benchmark (issue 14): one server under two clients stepping batches, one client
opening and closing sessions in a loop, and one that keeps vanishing without closing (SIGKILL),
for a configurable time. The steppers run alone for the first fifth, the churner joins for the
second and the vanishing client for the rest; reported: the steppers' throughput in each phase
(under churn against alone is the issue's target), the CPU the churning and vanishing clients
themselves used, step latency percentiles per fifth, errors, the server's resident memory (last
tenth against the first tenth of the last phase, once every client has started), and whether
every session was freed at the end (all `--max-sessions` open again).

Usage: soak.py KINECORR_BIN [--minutes 1] [--out DIR]
"""

import argparse
import json
import multiprocessing as mp
import os
import pathlib
import resource
import signal
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "client_py"))

from kinecorr_client import LocalServer, Session  # noqa: E402

MAX_SESSIONS = 8


def stepper(endpoint, envs, seconds, out):
    """Steps zero actions; records (time, latency) per request and any error."""
    s = Session(endpoint, envs, seed=envs)
    zeros = np.zeros((envs, s.action_size), np.float32)
    samples, errors, end = [], [], time.time() + seconds
    while (t := time.time()) < end:
        try:
            s.step(zeros)
            samples.append((t, time.time() - t))
        except Exception as e:  # noqa: BLE001 (every failure is a finding)
            errors.append(repr(e))
    s.close()
    out.put({"envs": envs, "samples": samples, "errors": errors})


def churner(endpoint, start, seconds, out, nice=0):
    """Opens a 4-env session, steps it 5 times, closes it; again and again."""
    os.nice(nice)
    time.sleep(max(0.0, start - time.time()))
    opened, errors, end = 0, [], time.time() + seconds
    while time.time() < end:
        try:
            s = Session(endpoint, 4, seed=opened)
            for _ in range(5):
                s.step(np.zeros((4, s.action_size), np.float32))
            s.close()
            opened += 1
        except Exception as e:  # noqa: BLE001
            errors.append(repr(e))
            time.sleep(0.2)
    out.put({"churned": opened, "errors": errors, "churner_cpu_s": cpu_s(resource.RUSAGE_SELF)})


def vanisher_child(endpoint):
    s = Session(endpoint, 4, seed=7)
    while True:
        s.step(np.zeros((4, s.action_size), np.float32))


def vanisher(endpoint, start, seconds, out, nice=0):
    """Every 3 s: a client process opens a session, steps, and is killed without closing."""
    os.nice(nice)  # inherited by the vanishing children
    time.sleep(max(0.0, start - time.time()))
    killed, end = 0, time.time() + seconds
    ctx = mp.get_context("spawn")
    while time.time() < end:
        p = ctx.Process(target=vanisher_child, args=(endpoint,))
        p.start()
        time.sleep(3.0)
        os.kill(p.pid, signal.SIGKILL)
        p.join()
        killed += 1
    # The killed clients' CPU: each was reaped by join, so it counts among this one's children.
    out.put({"vanished": killed, "vanisher_cpu_s": cpu_s(resource.RUSAGE_SELF) + cpu_s(resource.RUSAGE_CHILDREN)})


def cpu_s(who) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def rss_mb(pid):
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binary")
    ap.add_argument("--minutes", type=float, default=1.0)
    ap.add_argument("--out", default=str(pathlib.Path.home() / ".cache/kinecorr/bench/soak"))
    ap.add_argument(
        "--load-nice", type=int, default=0, help="run the churning and vanishing clients at this niceness (separates their CPU from the server's cost)"
    )
    a = ap.parse_args()
    os.environ["KINECORR_BIN"] = a.binary
    seconds = 60 * a.minutes
    server = LocalServer("--max-sessions", str(MAX_SESSIONS), "--lease-s", "30")
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    t0 = time.time()
    churn_start, vanish_start = t0 + seconds / 5, t0 + 2 * seconds / 5
    procs = [ctx.Process(target=stepper, args=(server.endpoint, n, seconds, q)) for n in (32, 8)]
    procs += [
        ctx.Process(target=churner, args=(server.endpoint, churn_start, seconds * 4 / 5 - 1, q, a.load_nice)),
        ctx.Process(target=vanisher, args=(server.endpoint, vanish_start, seconds * 3 / 5 - 4, q, a.load_nice)),
    ]
    for p in procs:
        p.start()
    rss, results = [], []
    # Drain the queue while waiting: a child cannot exit before its (large) result is read.
    while len(results) < len(procs):
        rss.append((time.time() - t0, rss_mb(server.proc.pid)))
        deadline = time.time() + 1.0
        while time.time() < deadline and len(results) < len(procs):
            try:
                results.append(q.get(timeout=max(0.01, deadline - time.time())))
            except Exception:  # noqa: BLE001 (queue.Empty)
                pass
    for p in procs:
        p.join()
    # Every session freed: all MAX_SESSIONS open again (the vanished ones through their tokens).
    time.sleep(1.0)
    free = []
    try:
        for _ in range(MAX_SESSIONS):
            free.append(Session(server.endpoint, 1))
        freed = True
    except Exception as e:  # noqa: BLE001
        freed, why = False, repr(e)
    for s in free:
        s.close()
    server.close()
    report = {"minutes": a.minutes, "load_nice": a.load_nice, "sessions_freed": freed, "errors": [], "steppers": []}
    for r in results:
        report["errors"] += r.get("errors", [])
        if "envs" in r:
            t = np.array([s[0] for s in r["samples"]]) - t0
            lat = np.array([s[1] for s in r["samples"]]) * 1e3
            alone, churn, both = t < seconds / 5, (t >= seconds / 5) & (t < 2 * seconds / 5), t >= 2 * seconds / 5
            rate = lambda m, span, envs=r["envs"]: envs * m.sum() / span  # noqa: E731
            fifths = [np.percentile(lat[(t >= k * seconds / 5) & (t < (k + 1) * seconds / 5)], [50, 99]).round(2).tolist() for k in range(5)]
            report["steppers"].append(
                {
                    "envs": r["envs"],
                    "env_steps_per_s_alone": rate(alone, seconds / 5),
                    "env_steps_per_s_under_churn": rate(churn, seconds / 5),
                    "env_steps_per_s_under_churn_and_vanishing": rate(both, seconds * 3 / 5),
                    "latency_ms_p50_p99_per_fifth": fifths,
                }
            )
        report.update({k: v for k, v in r.items() if k in ("churned", "vanished", "churner_cpu_s", "vanisher_cpu_s")})
    # Memory over the last phase: from a tenth of the way into it (every client started, the
    # allocator's working set reached) to the end.
    warm = [m for s, m in rss if s > 2 * seconds / 5 + seconds * 3 / 50]
    tenth = max(1, len(warm) // 10)
    report["rss_mb_first_tenth"], report["rss_mb_last_tenth"] = float(np.mean(warm[:tenth])), float(np.mean(warm[-tenth:]))
    report["rss_mb_per_second"] = [round(m, 2) for _, m in rss]
    if not freed:
        report["not_freed"] = why
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "soak.json").write_text(json.dumps(report, indent=1))
    for s in report["steppers"]:
        alone, churn, both = (s[f"env_steps_per_s_{k}"] for k in ("alone", "under_churn", "under_churn_and_vanishing"))
        print(
            f"stepper {s['envs']:2d} envs: {alone:.0f} env-steps/s alone, {churn:.0f} under churn ({100 * churn / alone:.0f}%; target 90%), "
            f"{both:.0f} with the vanishing client too ({100 * both / alone:.0f}%); latency p50/p99 ms per fifth {s['latency_ms_p50_p99_per_fifth']}"
        )
    print(
        f"CPU of the load itself: the churner {report.get('churner_cpu_s', 0) / (seconds * 4 / 5):.2f} cores over its phases, "
        f"the vanishing clients {report.get('vanisher_cpu_s', 0) / (seconds * 3 / 5):.2f} cores over theirs (this machine: {os.cpu_count()})"
    )
    print(
        f"churned sessions {report.get('churned')}, vanished clients {report.get('vanished')}, errors {len(report['errors'])}, "
        f"every session freed at the end: {freed}; server RSS {report['rss_mb_first_tenth']:.1f} MB -> {report['rss_mb_last_tenth']:.1f} MB "
        f"({100 * (report['rss_mb_last_tenth'] / report['rss_mb_first_tenth'] - 1):+.1f}%)"
    )
    ok = freed and not report["errors"] and report["rss_mb_last_tenth"] <= 1.05 * report["rss_mb_first_tenth"]
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
