# What the bash drivers in scripts/ share. Source it from the repository root, after the cd:
#   cd "$(dirname "$0")/.."
#   source scripts/lib.sh
# It sets and exports
#   LCAGENT_BIN     the lcagent binary: $LCAGENT_BIN when set, else ${LCAGENT_BUILD_DIR:-build}/lcagent
#   LCAGENT_PYTHON  the Python that runs the scripts' .py files: $LCAGENT_PYTHON when set, else
#   PY              /usr/bin/python3 when it exists (Debian's, with the python3-matplotlib, -numpy and
#                   -h5py of install-deps.sh; a pyenv or venv python3 first on PATH may lack them),
#                   else python3; PY is the same, the short name the drivers use
# and defines
#   lcagent_need_bin      exits the driver with the fix when $LCAGENT_BIN is not there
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
