#!/usr/bin/env bash
# Retargeting speed and residual on the default walk: 20 s at 50 Hz (1,001 frames) onto H1, on one
# core, five runs; prints the median frames/s, its ratio to the 1,000 frames/s target and to real
# time (50 frames/s), and the residual. Usage: bash bench/retarget/run.sh [runs (5)]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
runs="${1:-5}"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -p kinecorr
out="$KINECORR_CACHE/bench"
mkdir -p "$out"
for k in $(seq "$runs"); do
    taskset -c 0 "$CARGO_TARGET_DIR/release/kinecorr" retarget --duration 20 --out "$out/retarget.json" --json
done > "$out/retarget-runs.jsonl"
python3 - "$out/retarget-runs.jsonl" <<'PY'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
fps = statistics.median(r["frames_per_second"] for r in runs)
r = runs[0]
print(f"frames: {r['frames']} ({r['duration_s']} s at {r['rate_hz']} Hz), {len(runs)} runs on one core")
print(f"median speed: {fps:.0f} frames/s = {fps / 1000:.2f}x the 1,000 frames/s target = {fps / r['rate_hz']:.0f}x real time")
print(f"residual (mean matched-node distance): mean {r['residual_cm_mean']:.2f} cm, worst frame {r['residual_cm_max']:.2f} cm")
PY
