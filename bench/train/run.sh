#!/usr/bin/env bash
# Where a training iteration's time goes: the walking run's PPO against a local server, each part
# timed, with the same batch stepped in-process as the anchor (bench/train/bench.py).
# Usage: bash bench/train/run.sh [timed iterations (4)]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -p kinecorr -p kinecorr-bench-sim
venv="$(kinecorr_venv venv-test tests/requirements.txt)"
PYTHONPATH="$KINECORR_ROOT/client_py:$KINECORR_ROOT/training" "$venv/bin/python" bench/train/bench.py \
    "$CARGO_TARGET_DIR/release/kinecorr" "$CARGO_TARGET_DIR/release/bench-sim" "$KINECORR_MOTION_DIR" --iterations "${1:-4}"
