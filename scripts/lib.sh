# What the bash drivers in scripts/ share. Source it from the repository root, after the cd:
#   cd "$(dirname "$0")/.."
#   source scripts/lib.sh
# It sets and exports
#   LCAGENT_BIN     the lcagent binary: $LCAGENT_BIN when set, else ${LCAGENT_BUILD_DIR:-build}/lcagent
#                   (lcagent_pin below replaces it with the pinned copy)
#   LCAGENT_PYTHON  the Python that runs the scripts' .py files: $LCAGENT_PYTHON when set, else
#   PY              /usr/bin/python3 when it exists (Debian's, with the python3-matplotlib, -numpy and
#                   -h5py of install-deps.sh; a pyenv or venv python3 first on PATH may lack them),
#                   else python3; PY is the same, the short name the drivers use
# and defines
#   lcagent_need_bin      exits the driver with the fix when $LCAGENT_BIN is not there
#   lcagent_pin OUT_DIR   the binary a long, resumable driver keeps using (see below)
# It sets no shell options; the drivers set their own (set -euo pipefail).

LCAGENT_BIN=${LCAGENT_BIN:-${LCAGENT_BUILD_DIR:-build}/lcagent}
if [[ -z ${LCAGENT_PYTHON:-} ]]; then
  LCAGENT_PYTHON=python3
  [[ -x /usr/bin/python3 ]] && LCAGENT_PYTHON=/usr/bin/python3
fi
PY=$LCAGENT_PYTHON
export LCAGENT_BIN LCAGENT_PYTHON PY

# Exits (status 1) with the fix when $LCAGENT_BIN is missing or not executable.
lcagent_need_bin() {
  [[ -x $LCAGENT_BIN ]] && return 0
  echo "$(basename "$0" .sh): $LCAGENT_BIN is missing; build first: ./scripts/test.sh or cmake --build" \
    "${LCAGENT_BUILD_DIR:-build} (or point LCAGENT_BIN at a built lcagent)" >&2
  exit 1
}

# lcagent_pin OUT_DIR: the first call copies $LCAGENT_BIN to OUT_DIR/bin/lcagent and the tree's
# assets/ to OUT_DIR/bin/assets, and records the tree's commit in OUT_DIR/bin/COMMIT (`git rev-parse
# HEAD`, then one "dirty: <git status --short line>" per uncommitted change); every call then sets
# and exports LCAGENT_BIN and LCAGENT_ASSETS to that copy (absolute paths), so a driver resumed
# later, however the tree or the build changed meanwhile, keeps running the binary it started with.
# With LCAGENT_BIN pointing outside this tree, COMMIT still names this tree's commit.
lcagent_pin() {
  local out=${1:?usage: lcagent_pin OUT_DIR} bin
  mkdir -p "$out/bin"
  if [[ ! -x $out/bin/lcagent ]]; then
    lcagent_need_bin
    cp "$LCAGENT_BIN" "$out/bin/lcagent"
    cp -r assets "$out/bin/assets"
    { git rev-parse HEAD; git status --short | sed 's/^/dirty: /'; } > "$out/bin/COMMIT"
  fi
  case $out in
    /*) bin=$out/bin ;;
    *) bin=$PWD/$out/bin ;;
  esac
  export LCAGENT_BIN="$bin/lcagent" LCAGENT_ASSETS="$bin/assets"
}
