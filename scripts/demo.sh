#!/usr/bin/env bash
# The main job on the embedded default: first the shipped walking policy (models/h1_walk) plays
# the pinned evaluation (metrics and a GIF of H1 walking with the person); then the correspondence
# between the project's human skeleton and the Unitree H1 at rest (the paper's Figure 1 pair); the
# default human walk (DeepMimic, downloaded once) calibrated and retargeted to H1; then a short PPO
# training run on the H1 walking task through a local server that the client starts itself.
# The release binary is the one scripts/test.sh builds (nothing compiles again after it); the
# Python environment and the walk download in the background while it compiles.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$KINECORR_ROOT"
logs="$(mktemp -d)"
kinecorr_background venv "$logs" kinecorr_venv venv-test tests/requirements.txt
kinecorr_background data "$logs" kinecorr_fetch_motion
kinecorr_phase "cargo build (release binary)" cargo build --locked --release -p kinecorr
kinecorr_wait data "$logs"
kinecorr_wait venv "$logs"
venv="$(cat "$logs/venv.out")"
export KINECORR_MOTION_DIR="$KINECORR_CACHE/data/deepmimic"
kinecorr="$CARGO_TARGET_DIR/release/kinecorr"
out="$KINECORR_CACHE/out"
mkdir -p "$out"
echo "The shipped walking policy (models/h1_walk), 16 starts at evenly spaced phases, 20 s each:"
KINECORR_BIN="$kinecorr" PYTHONPATH="$KINECORR_ROOT/client_py:$KINECORR_ROOT/training" kinecorr_phase "shipped policy" "$venv/bin/python" -m kinecorr_training.play \
    models/h1_walk/model.pt --out "$out/shipped"
echo
"$kinecorr" match --expert configs/robots/human24.urdf --learner configs/robots/h1.urdf --config configs/correspondence.toml
echo
kinecorr_phase "retarget" "$kinecorr" retarget --config configs/retarget.toml --robot configs/robots/h1.urdf --duration 20 --out "$out/h1_walk.json"
echo
KINECORR_BIN="$kinecorr" PYTHONPATH="$KINECORR_ROOT/client_py:$KINECORR_ROOT/training" kinecorr_phase "training" "$venv/bin/python" -m kinecorr_training.train \
    --config configs/train.toml --log-dir "$out/train" "$@"
kinecorr_phase_total
