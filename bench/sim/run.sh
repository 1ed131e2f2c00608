#!/usr/bin/env bash
# Throughput of the batched H1 imitation task (rapier, reward and observations included) on 1 and
# 2 threads, next to MuJoCo stepping the same H1 with the same PD at 50 Hz, in one run:
#   (a) MuJoCo at its H1 default (dt 0.002 x 10) vs Kinecorr as configured (one 0.02 s step
#       with the corrected spring PD, which passes the time-step test and the fidelity marks);
#   (b) MuJoCo at a 2.5x longer step (0.005 x 4 per control step), for reference.
# Then fidelity against MuJoCo at its H1 default (bench/sim/fidelity.py): standing at the task's
# gains, and the retargeted walk's PD targets replayed open loop, for the shipped task config and
# for rapier's motors at 4 substeps (the previous configuration).
# Usage: bash bench/sim/run.sh [envs (16)] [seconds per measurement (3)]
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
envs="${1:-16}"
seconds="${2:-3}"
kinecorr_fetch_motion >/dev/null
cargo build --locked --release -p kinecorr-bench-sim
venv="$(kinecorr_venv venv-bench-sim bench/sim/requirements.txt)"
out="$KINECORR_CACHE/bench"
mkdir -p "$out"
"$CARGO_TARGET_DIR/release/bench-sim" "$KINECORR_MOTION_DIR" "$envs" "$seconds" > "$out/sim-kinecorr.json"
"$venv/bin/python" bench/sim/mujoco_h1.py configs/robots/h1.urdf configs/h1_imitation.toml --dt 0.002 --substeps 10 --seconds "$seconds" > "$out/sim-mujoco-default.json"
"$venv/bin/python" bench/sim/mujoco_h1.py configs/robots/h1.urdf configs/h1_imitation.toml --dt 0.005 --substeps 4 --seconds "$seconds" > "$out/sim-mujoco-same-dt.json"
python3 - "$out" <<'PY'
import json, sys
d = sys.argv[1]
k = json.load(open(f"{d}/sim-kinecorr.json"))
a = json.load(open(f"{d}/sim-mujoco-default.json"))
b = json.load(open(f"{d}/sim-mujoco-same-dt.json"))
one, two = k["env_steps_per_s_1_threads"], k["env_steps_per_s_2_threads"]
print(f"Kinecorr ({k['envs']} envs, dt {k['dt']} x {k['decimation']} in {k['substeps']} substeps, {k.get('pd', 'motor')} PD): {one:.0f} env-steps/s on 1 thread, {two:.0f} on 2 ({two / one:.2f}x)")
print(f"MuJoCo {a['mujoco']} dt {a['dt']} x {a['substeps']} (its H1 default): {a['env_steps_per_s']:.0f} env-steps/s on 1 thread")
print(f"MuJoCo dt {b['dt']} x {b['substeps']} (a 2.5x longer MuJoCo step, for reference): {b['env_steps_per_s']:.0f} env-steps/s on 1 thread")
print(f"(a) what users run, per core: Kinecorr / MuJoCo = {one / a['env_steps_per_s']:.2f}x")
print(f"(b) against that longer MuJoCo step, per core: Kinecorr / MuJoCo = {one / b['env_steps_per_s']:.2f}x")
print(f"one step (1 env, 1 thread): {k['step_us']:.0f} us in all; physics {k['physics_us']:.0f} us, observation {k['observation_us']:.1f} us, "
      f"reward and bookkeeping {max(0.0, k['reward_and_rest_us']):.0f} us; a reset rebuilds the world in {k['world_rebuild_us']:.0f} us")
PY

"$CARGO_TARGET_DIR/release/bench-sim" fidelity "$KINECORR_MOTION_DIR" configs/h1_imitation.toml "$out/fidelity-trajectory.json" > "$out/fidelity-rapier.json"
"$venv/bin/python" bench/sim/mujoco_h1.py configs/robots/h1.urdf configs/h1_imitation.toml --dt 0.002 --substeps 10 --fidelity "$out/fidelity-trajectory.json" > "$out/fidelity-mujoco.json"
echo "fidelity, shipped config:"
"$venv/bin/python" bench/sim/fidelity.py "$out/fidelity-rapier.json" "$out/fidelity-mujoco.json"
sed 's/^substeps = .*/substeps = 4/; s/^pd = .*/pd = "motor"/' configs/h1_imitation.toml > "$out/task-motor4.toml"
"$CARGO_TARGET_DIR/release/bench-sim" fidelity "$KINECORR_MOTION_DIR" "$out/task-motor4.toml" "$out/fidelity-trajectory.json" > "$out/fidelity-rapier-motor4.json"
echo "fidelity, rapier motors at 4 substeps:"
"$venv/bin/python" bench/sim/fidelity.py "$out/fidelity-rapier-motor4.json" "$out/fidelity-mujoco.json"
echo "upstream estimate, a sparse multibody mass matrix (same arithmetic):"
"$CARGO_TARGET_DIR/release/bench-mass-matrix"
