#!/usr/bin/env bash
# Transport benchmark: remote vs in-process batched stepping and the per-request overhead, with
# gymnasium's AsyncVectorEnv as the anchor. Usage: bash bench/transport/run.sh [sizes...]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -p kinecorr -p kinecorr-bench-sim -p kinecorr-bench-transport
venv="$(kinecorr_venv venv-test tests/requirements.txt)"
"$venv/bin/python" bench/transport/bench.py "$CARGO_TARGET_DIR/release/kinecorr" "$CARGO_TARGET_DIR/release/bench-sim" "$KINECORR_MOTION_DIR" --rust-client "$CARGO_TARGET_DIR/release/bench-transport" ${1:+--sizes "$@"}
