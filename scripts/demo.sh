#!/usr/bin/env bash
# The main job on the embedded default. Today: the correspondence between the project's human
# skeleton and the Unitree H1 at rest (the paper's Figure 1 pair), then the default human walk
# (DeepMimic, downloaded once) calibrated and retargeted to H1 for 20 s at the 50 Hz control rate.
# Later issues grow this into the H1 walking training demo.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$KINECORR_ROOT"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -p kinecorr
kinecorr="$CARGO_TARGET_DIR/release/kinecorr"
"$kinecorr" match --expert configs/robots/human24.urdf --learner configs/robots/h1.urdf --config configs/correspondence.toml
echo
out="$KINECORR_CACHE/out"
mkdir -p "$out"
"$kinecorr" retarget --config configs/retarget.toml --robot configs/robots/h1.urdf --duration 20 --out "$out/h1_walk.json" "$@"
