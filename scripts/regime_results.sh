#!/usr/bin/env bash
# The paper's exploration claim in its own regime (issue 18): the grid policy head (no object
# prior), ours (VLM sub-goal rewards) against the baseline (env reward only) and the oracle, plus
# the untrained greedy success of both heads at round 0; then the figures and tables.
#   usage: scripts/regime_results.sh [OUT_DIR] [SEEDS]
#   e.g.   scripts/regime_results.sh out/regime "0 1 2"
# Runs go two at a time (JOBS). The first call copies the binary (LCAGENT_BIN, default build/lcagent)
# and assets/ into OUT_DIR/bin and records the commit (lcagent_pin, scripts/lib.sh), so every run of
# the grid uses one binary however the tree changes later; an existing run is resumed and a finished
# one skipped, so the script picks up where the last session stopped. Budgets, the head, the reward
# sources and the evaluation schedule: env vars below (the issue's budgets: stack 1e5, Triple Stack
# >= 3e5). E.g. the head search: HEAD=mixture REWARDS= ORACLE=all ONLY=stack STACK_STEPS=300000
# scripts/regime_results.sh out/heads "0 1". TRAIN_FLAGS go to every new training run (its
# config.json records them; use one OUT_DIR per set of flags), e.g. the head that learns:
# HEAD=mixture TRAIN_FLAGS="--bc-symmetry true --bc-shift 4" ONLY=train scripts/regime_results.sh OUT.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
OUT=${1:-out/regime}
SEEDS=${2:-"0 1 2"}
JOBS=${JOBS:-2}
GRASP_STEPS=${GRASP_STEPS:-20000}
STACK_STEPS=${STACK_STEPS:-100000}
TRIPLE_STEPS=${TRIPLE_STEPS:-300000}
ROUND0_EPISODES=${ROUND0_EPISODES:-1000}
ONLY=${ONLY:-all}  # all, train (every task, no round 0), round0, grasp, stack, triple
HEAD=${HEAD:-grid}          # the policy head of the training runs (grid, mixture; round 0 measures pointer and grid)
REWARDS=${REWARDS:-"vlm env"}  # reward sources run for every seed
ORACLE=${ORACLE:-first}     # the oracle: first (the first seed), all (every seed) or none
EVAL_EVERY=${EVAL_EVERY:-1} # --eval-every of new runs
TRAIN_FLAGS=${TRAIN_FLAGS:-}  # more train flags for new runs

lcagent_pin "$OUT"
export OUT ROUND0_EPISODES EVAL_EVERY TRAIN_FLAGS

# One training run: TASK_DIR HEAD REWARDS SEED STEPS TARGET TASK. Resumes or skips what exists.
run_one() {
  local taskdir=$1 head=$2 rewards=$3 seed=$4 steps=$5 target=$6 task=$7 attempt
  local dir="$OUT/$head/$taskdir/${rewards}_seed$seed"
  mkdir -p "$(dirname "$dir")"
  [[ -f $dir.json ]] && { echo "$dir: done before"; return 0; }
  # A run that dies (Mesa's software rasteriser has crashed inside swrast_dri.so) is resumed from
  # its last checkpoint: it loses at most the round in flight.
  for attempt in 1 2 3; do
    if [[ -f $dir/config.json ]]; then
      "$LCAGENT_BIN" train --resume "$dir" --steps "$steps" --quiet --json > "$dir.json.tmp" && break
    else
      "$LCAGENT_BIN" train --task "$task" --policy-head "$head" --rewards "$rewards" --seed "$seed" \
        --steps "$steps" --target-success "$target" --eval-every "$EVAL_EVERY" $TRAIN_FLAGS --out "$dir" --quiet --json \
        > "$dir.json.tmp" && break
    fi
    echo "$dir: attempt $attempt failed; resuming" >&2
    [[ $attempt == 3 ]] && return 1
  done
  mv "$dir.json.tmp" "$dir.json"
  echo "$dir: $("$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); f=j["final"]; print(f["env_steps"], "steps, success", f["eval_success"], ", env rewards", f["env_rewards"])' "$dir.json")"
}

# The untrained policy's greedy success (round 0 of a run, evaluated on ROUND0_EPISODES seeds):
# TASK_DIR HEAD SEED TASK. The one training round after it is kept tiny (1 episode, 1 step budget).
round0_one() {
  local taskdir=$1 head=$2 seed=$3 task=$4
  local dir="$OUT/round0/$head/$taskdir/seed$seed"
  mkdir -p "$(dirname "$dir")"
  [[ -f $dir/metrics.csv ]] && { echo "$dir: done before"; return 0; }
  rm -rf "$dir"
  "$LCAGENT_BIN" train --task "$task" --policy-head "$head" --rewards env --seed "$seed" --steps 1 \
    --episodes-per-round 1 --eval-episodes "$ROUND0_EPISODES" --out "$dir" --quiet --json > /dev/null ||
    { echo "$dir: failed" >&2; rm -rf "$dir"; return 1; }
  echo "$dir: round 0 success $(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "eval_success") c = i } NR == 2 { print $c }' "$dir/metrics.csv")"
}
export -f run_one round0_one

TASKS=("grasp_red|Grasp the red object|0.9|$GRASP_STEPS"
       "stack_red_on_blue|Stack the red object on the blue object|0.9|$STACK_STEPS"
       "triple_stack|Stack all three objects|0.5|$TRIPLE_STEPS")
jobs_file="$OUT/jobs.txt"
: > "$jobs_file"
add() { printf '%q ' "$@" >> "$jobs_file"; echo >> "$jobs_file"; }
if [[ $ONLY == all || $ONLY == round0 ]]; then
  for t in "${TASKS[@]}"; do
    IFS='|' read -r dir task _ _ <<< "$t"
    for head in pointer grid; do for s in $SEEDS; do add round0_one "$dir" "$head" "$s" "$task"; done; done
  done
fi
# Cheap tasks first; per task the seeds interleave ours and the baseline, so a partial grid
# still compares the two; the oracle (one seed) last.
for t in "${TASKS[@]}"; do
  IFS='|' read -r dir task target steps <<< "$t"
  [[ $ONLY == all || $ONLY == train || $dir == *"$ONLY"* ]] || continue
  for s in $SEEDS; do
    for r in $REWARDS; do add run_one "$dir" "$HEAD" "$r" "$s" "$steps" "$target" "$task"; done
    if [[ $ORACLE == all ]]; then add run_one "$dir" "$HEAD" oracle "$s" "$steps" "$target" "$task"; fi
  done
  if [[ $ORACLE == first ]]; then add run_one "$dir" "$HEAD" oracle "${SEEDS%% *}" "$steps" "$target" "$task"; fi
done
echo "regime_results: $(wc -l < "$jobs_file") jobs, $JOBS at a time, binary of $(head -1 "$OUT/bin/COMMIT")"
# -d '\n': one job a line, the %q quoting left to bash.
xargs -d '\n' -P "$JOBS" -I{} bash -c '{}' < "$jobs_file"
"$PY" scripts/plot_regime.py "$OUT" --head "$HEAD"
