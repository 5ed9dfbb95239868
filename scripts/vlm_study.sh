#!/usr/bin/env bash
# The paper's VLM data-size study; a thin wrapper over `lcagent vlm-study` (which renders the data,
# trains every size, and writes study.csv, study_per_caption.csv and config.json), then the figure
# OUT_DIR/study.png from study.csv with scripts/plot_vlm_study.py when matplotlib is installed.
#   usage: scripts/vlm_study.sh [OUT_DIR] [SIZES] [HELDOUT] [MIN_EPOCHS]   (SAMPLES_SEEN, THREADS from the env)
#   e.g.   scripts/vlm_study.sh out/vlm_study 100,300,1000,3000,10000 2000 40
# Extra lcagent options after the fourth argument are passed on (e.g. --resume).
# The binary: LCAGENT_BIN (default build/lcagent); the Python: LCAGENT_PYTHON (scripts/lib.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
lcagent_need_bin
OUT=${1:-out/vlm_study}
export EGL_PLATFORM=${EGL_PLATFORM:-surfaceless}
"$LCAGENT_BIN" vlm-study --out "$OUT" --sizes "${2:-100,300,1000,3000,10000}" --heldout "${3:-2000}" \
    --min-epochs "${4:-40}" --min-samples "${SAMPLES_SEEN:-40000}" --threads "${THREADS:-1}" "${@:5}"
if "$PY" -c "import matplotlib" 2>/dev/null; then
  "$PY" scripts/plot_vlm_study.py "$OUT/study.csv" "$OUT/study.png"
else
  echo "no matplotlib here: draw the figure with python3 scripts/plot_vlm_study.py $OUT/study.csv $OUT/study.png" >&2
fi
