#!/usr/bin/env bash
# Experience reuse over sequential tasks (issue 15, the paper's section 5.2 figure): the curriculum
# [T_RB, T_BG, T_GR] with reuse of the lifelong store against the same tasks learned from scratch,
# several seeds; then the figure and table.
#   usage: scripts/reuse_results.sh [OUT_DIR] [SEEDS]
#   e.g.   scripts/reuse_results.sh out/reuse "0 1 2"
# Each curriculum is `lcagent curriculum` in OUT_DIR/seed<S>/{reuse,scratch} with its own store;
# re-running the script continues every curriculum where it stopped (finished tasks are kept).
# The two curricula of a seed run side by side (JOBS=2).
# The first call copies the binary (LCAGENT_BIN, default build/lcagent) and assets/ into
# OUT_DIR/bin and records the commit (lcagent_pin, scripts/lib.sh), so every curriculum of OUT_DIR
# uses one binary. TRAIN_FLAGS go to every curriculum (use one OUT_DIR per set), e.g. the paper's
# regime: TRAIN_FLAGS="--policy-head mixture --bc-symmetry true --bc-shift 4" STEPS=500000.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
OUT=${1:-out/reuse}
SEEDS=${2:-"0 1 2"}
JOBS=${JOBS:-2}
STEPS=${STEPS:-20000}     # env-step budget per task
TRAIN_FLAGS=${TRAIN_FLAGS:-}  # more curriculum flags
TASKS="Stack the red object on the blue object;Stack the blue object on the green object;Stack the green object on the red object"
lcagent_pin "$OUT"
export OUT STEPS TASKS TRAIN_FLAGS

one() {  # one SEED on|off
  local name; name=$([[ $2 == on ]] && echo reuse || echo scratch)
  local dir="$OUT/seed$1/$name"
  mkdir -p "$OUT/seed$1"
  "$LCAGENT_BIN" curriculum --tasks "$TASKS" --reuse "$2" --store "$OUT/seed$1/store_$name" --out "$dir" --seed "$1" \
    --steps "$STEPS" --target-success 0.9 $TRAIN_FLAGS --quiet --json > "$dir.json"
  echo "$dir: done"
}
export -f one
for s in $SEEDS; do printf '%s on\n%s off\n' "$s" "$s"; done | xargs -P "$JOBS" -L 1 bash -c 'one "$0" "$1"'
"$PY" scripts/plot_reuse.py "$OUT"
