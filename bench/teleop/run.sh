#!/usr/bin/env bash
# The teleoperation benchmark (docs/teleop.md): `kinecorr teleop` with the scripted Panda leader
# on every motion, once with the correspondence RMP follower and once with the damped-least-squares
# IK follower (the anchor, same run, same machine), all pinned to one core. Reports the whole
# control cycle (read the leader, every RMP, resolve, integrate, publish: median and p99) and the
# tracking figures: d_C, tool error, joint-limit and speed margins, obstacle and self distances.
# The last row is an unreachable leader (the reach scaled 5x, past the UR10e's workspace).
# Usage: bash bench/teleop/run.sh
source "$(dirname "${BASH_SOURCE[0]}")/../../scripts/env.sh"
cd "$KINECORR_ROOT"
cargo build --locked --release -q -p kinecorr
bin="$CARGO_TARGET_DIR/release/kinecorr"
out="$KINECORR_CACHE/bench/teleop"
mkdir -p "$out"
far="$out/unreachable.toml"
{ sed -n '/^\[\[obstacle\]\]/,$!p' configs/teleop.toml | sed 's/^scale = "reach".*/scale = "fixed"\nscale_factor = 5.0/'; } > "$far"
pin=""
command -v taskset >/dev/null && pin="taskset -c 0"
port=$((20000 + RANDOM % 20000))
for motion in reach circle pick_place overreach; do
    for follower in rmp ik; do
        config=configs/teleop.toml
        [ "$motion" = overreach ] && config="$far"
        $pin "$bin" teleop --config "$config" --leader "scripted:$motion" --follower "$follower" \
            --listen "tcp/127.0.0.1:$port" --report "$out/$motion-$follower.json" 2>/dev/null >/dev/null
    done
done
python3 bench/teleop/report.py "$out"
venv="$(kinecorr_venv venv-test tests/requirements.txt)"
"$venv/bin/python" scripts/draw_teleop.py "$out/pick_place-rmp.json" "$out" >/dev/null && echo "pictures: $out/teleop.gif, $out/teleop.png"
