#!/usr/bin/env bash
# The matching benchmark: Kinecorr against pygmtools (numpy backend) on the same instances, in one
# run. Usage: bash bench/match/run.sh [instances per family (100)] [pygmtools reps (5)] [config (configs/correspondence.toml)]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
per_family="${1:-100}"
reps="${2:-5}"
config="${3:-configs/correspondence.toml}"
cargo build --locked --release -p kinecorr-bench-match
venv="$(kinecorr_venv venv-bench-match bench/match/requirements.txt)"
out="$KINECORR_CACHE/bench"
mkdir -p "$out"
"$CARGO_TARGET_DIR/release/bench-match" "$out/match.json" "$per_family" "$config"
# One BLAS thread (both sides run on one core); the OpenBLAS core-type override that this machine
# sets for old OpenBLAS builds only slows current numpy, so it is dropped for this command alone.
env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=1 \
    "$venv/bin/python" -W ignore bench/match/compare.py "$out/match.json" --reps "$reps" --markdown "$out/match.md"
