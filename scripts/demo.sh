#!/usr/bin/env bash
# The main job on the embedded default. Today: the correspondence between the project's human
# skeleton and the Unitree H1 at rest (the paper's Figure 1 pair). Later issues grow this into
# the H1 walking training demo.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$KINECORR_ROOT"
cargo build --locked --release -p kinecorr
"$CARGO_TARGET_DIR/release/kinecorr" match \
    --expert configs/robots/human24.urdf \
    --learner configs/robots/h1.urdf \
    --config configs/correspondence.toml "$@"
