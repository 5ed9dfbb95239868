#!/usr/bin/env bash
# The paper's VLM data-size study; a thin wrapper over `lcagent vlm-study` (which renders the data,
# trains every size, and writes study.csv, study_per_caption.csv, study.png and config.json).
#   usage: scripts/vlm_study.sh [OUT_DIR] [SIZES] [HELDOUT] [MIN_EPOCHS]   (SAMPLES_SEEN, THREADS from the env)
#   e.g.   scripts/vlm_study.sh out/vlm_study 100,300,1000,3000,10000 2000 40
# Extra lcagent options after the fourth argument are passed on (e.g. --resume).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${LCAGENT_BIN:-build/lcagent}
export EGL_PLATFORM=${EGL_PLATFORM:-surfaceless}
exec "$BIN" vlm-study --out "${1:-out/vlm_study}" --sizes "${2:-100,300,1000,3000,10000}" --heldout "${3:-2000}" \
    --min-epochs "${4:-40}" --min-samples "${SAMPLES_SEEN:-40000}" --threads "${THREADS:-1}" "${@:5}"
