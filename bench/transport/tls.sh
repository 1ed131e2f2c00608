#!/usr/bin/env bash
# What mutual TLS costs a one-env step, against plain TCP in the same run (bench/transport/tls.py).
# Usage: bash bench/transport/tls.sh [BLOCKS]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -q -p kinecorr
venv="$(kinecorr_venv venv-test tests/requirements.txt)"
KINECORR_BIN="$CARGO_TARGET_DIR/release/kinecorr" PYTHONPATH="$KINECORR_ROOT/client_py" "$venv/bin/python" bench/transport/tls.py "$@"
