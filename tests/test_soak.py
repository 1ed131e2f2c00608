"""The soak benchmark's short CI run (bench/soak/soak.py, about a minute against the debug
binary): zero errors, every session freed at the end, and the server's memory over the loaded
phase within 10% (the documented 30-minute run holds it to 5%: docs/benchmarks.md). Throughput
under churn is reported, not checked: it is a benchmark figure, not a test."""

import json
import subprocess
import sys

from conftest import ROOT


def test_a_one_minute_soak_has_no_errors_frees_every_session_and_keeps_memory_flat(tmp_path, kinecorr_bin):
    out = subprocess.run(
        [sys.executable, str(ROOT / "bench/soak/soak.py"), kinecorr_bin, "--minutes", "1", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    report = json.loads((tmp_path / "soak.json").read_text())
    assert report["errors"] == [] and report["sessions_freed"], out.stdout[-2000:] + out.stderr[-2000:]
    assert report["churned"] > 100 and report["vanished"] >= 6, report
    assert report["rss_mb_last_tenth"] <= 1.10 * report["rss_mb_first_tenth"], report["rss_mb_per_second"]
    assert all(s["env_steps_per_s_under_churn"] > 0 for s in report["steppers"])
