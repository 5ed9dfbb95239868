#!/usr/bin/env bash
# Runs, or goes on with, the full reproduction whose results are kept in the repository
# (results/full/, docs/reproduce.md "Keeping the results"): it puts the kept jobs into REPORT
# (default out/full), runs `lcagent reproduce --full --out REPORT` for the rest, and keeps what is
# finished back into results/full every 5 minutes and at the end. So a machine that loses REPORT
# between sessions loses only the runs in flight; commit results/full to keep the rest.
#   usage: scripts/reproduce-full.sh [REPORT] [lcagent reproduce flags, e.g. --only explore-grid]
# Needs the built binary ($LCAGENT_BIN or build/lcagent: ./scripts/test.sh or cmake --build build).
# Then `build/lcagent report results/full --docs docs/results --readme README.md` writes the
# results page and the README's table from what is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
lcagent_need_bin
KEEP=${LCAGENT_KEEP:-results/full}
REPORT=out/full
if [[ $# -gt 0 && $1 != -* ]]; then REPORT=$1; shift; fi
if [[ -f $KEEP/reproduction.json ]]; then "$PY" scripts/keep_results.py restore "$KEEP" "$REPORT"; fi
# A dry run writes no reproduction.json: nothing to keep.
keep() { if [[ -f $REPORT/reproduction.json ]]; then "$PY" scripts/keep_results.py save "$REPORT" "$KEEP"; fi; }
( while sleep 300; do keep 2> /dev/null; done ) > /dev/null 2>&1 &
saver=$!
trap 'pkill -P $saver 2> /dev/null; kill $saver 2> /dev/null || true' EXIT
status=0
EGL_PLATFORM=surfaceless "$LCAGENT_BIN" reproduce --full --out "$REPORT" "$@" || status=$?
keep
exit $status
