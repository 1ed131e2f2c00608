#!/usr/bin/env bash
# The soak benchmark (bench/soak/soak.py): two steppers, a session churner and a vanishing client
# on one server for N minutes (default 1; the documented run: 30). Exit status 1 on any error,
# a session left behind or resident memory growing over 5%.
# Usage: bash bench/soak/run.sh [minutes]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -q -p kinecorr
venv="$(kinecorr_venv venv-test tests/requirements.txt)"
"$venv/bin/python" bench/soak/soak.py "$CARGO_TARGET_DIR/release/kinecorr" --minutes "${1:-1}"
