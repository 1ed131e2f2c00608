#!/usr/bin/env bash
# Pictures of the default walk on H1: `bash scripts/pictures.sh figure` (PNG, calibration with X*)
# or `bash scripts/pictures.sh gif` (the retargeted motion). Writes under ~/.cache/kinecorr/out.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$KINECORR_ROOT"
what="${1:-figure}"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -p kinecorr
venv="$(kinecorr_venv venv-pictures scripts/pictures.requirements.txt)"
out="$KINECORR_CACHE/out"
mkdir -p "$out"
"$CARGO_TARGET_DIR/release/kinecorr" retarget --duration 2.54 --out "$out/h1_walk_short.json" --poses-out "$out/h1_walk_poses.json" >/dev/null
case "$what" in
    figure) PYTHONPATH="$KINECORR_ROOT/client_py:$KINECORR_ROOT/training" "$venv/bin/python" -m kinecorr_training.draw figure "$out/h1_walk_poses.json" "$out/calibration.png" ;;
    gif) PYTHONPATH="$KINECORR_ROOT/client_py:$KINECORR_ROOT/training" "$venv/bin/python" -m kinecorr_training.draw gif "$out/h1_walk_poses.json" "$out/retarget.gif" ;;
    *) echo "usage: scripts/pictures.sh figure|gif" >&2; exit 2 ;;
esac
