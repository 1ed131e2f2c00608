# Shared set-up for the project's scripts: caches live outside the clone so repeated runs are
# incremental. Source it; it defines KINECORR_CACHE, CARGO_TARGET_DIR and kinecorr_venv.
set -euo pipefail
KINECORR_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export KINECORR_CACHE="${KINECORR_CACHE:-$HOME/.cache/kinecorr}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$KINECORR_CACHE/target}"
mkdir -p "$KINECORR_CACHE"

# kinecorr_venv NAME REQUIREMENTS_FILE: creates (once) a virtual environment under the cache and
# installs the pinned requirements when they changed; prints its path.
kinecorr_venv() {
    local venv="$KINECORR_CACHE/$1" req="$2"
    local stamp="$venv/.requirements.sha256"
    local want
    want="$(sha256sum "$req" | cut -d' ' -f1)"
    if [ ! -x "$venv/bin/python" ]; then
        python3 -m venv "$venv" >&2
    fi
    if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
        "$venv/bin/pip" install --disable-pip-version-check -q -r "$req" >&2
        echo "$want" > "$stamp"
    fi
    echo "$venv"
}

# kinecorr_fetch_motion: makes sure the default walk is in the cache; prints its folder and exports
# KINECORR_MOTION_DIR.
kinecorr_fetch_motion() {
    KINECORR_MOTION_DIR="$(python3 "$KINECORR_ROOT/scripts/fetch_motion.py" "$KINECORR_CACHE/data")"
    export KINECORR_MOTION_DIR
    echo "$KINECORR_MOTION_DIR"
}
