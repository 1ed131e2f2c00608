#!/usr/bin/env bash
# Runs every test: formatting and lints (cargo fmt --check, clippy -D warnings; ruff format
# --check, ruff check), the Rust workspace, then the Python suite against the built binary.
# Everything Rust is built once, in the release profile the demo's binary uses too; clippy lints
# the workspace inside the test build (kinecorr_clippy_env), so no separate check build compiles
# the dependency tree again; the Python environment and the data download run in the background
# meanwhile (network, not CPU). Each phase
# prints its wall time to stderr (docs/setup.md has the breakdown from nothing).
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$KINECORR_ROOT"
logs="$(mktemp -d)"
kinecorr_background venv "$logs" kinecorr_venv venv-test tests/requirements.txt
kinecorr_background data "$logs" kinecorr_fetch_data
kinecorr_phase "cargo fmt --check" cargo fmt --all --check
kinecorr_wait data "$logs"
export KINECORR_MOTION_DIR="$KINECORR_CACHE/data/deepmimic" KINECORR_ROBOTS_DIR="$KINECORR_CACHE/data/robots"
(
    kinecorr_clippy_env
    kinecorr_phase "cargo test (release; clippy -D warnings on every workspace target)" \
        cargo test --workspace --release --locked -q
)
kinecorr_phase "cargo build (release binary)" cargo build --release --locked -p kinecorr
kinecorr_wait venv "$logs"
venv="$(cat "$logs/venv.out")"
kinecorr_phase "ruff" "$venv/bin/ruff" format --check --quiet .
"$venv/bin/ruff" check --quiet .
KINECORR_BIN="$CARGO_TARGET_DIR/release/kinecorr" PYTHONPATH="$KINECORR_ROOT/client_py:$KINECORR_ROOT/training" \
    kinecorr_phase "pytest" "$venv/bin/python" -m pytest -q -n 2 --timeout 600 --durations=25 tests
kinecorr_phase_total
