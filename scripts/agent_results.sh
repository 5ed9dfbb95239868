#!/usr/bin/env bash
# The agent's results (issue 5): learning curves of ours (VLM sub-goal rewards) against the
# env-reward baseline, several seeds, and the sparseness figure; then the plots.
#   usage: scripts/agent_results.sh [OUT_DIR] [SEEDS]
#   e.g.   scripts/agent_results.sh out/agent "0 1 2"
# Each run is `lcagent train` in OUT_DIR/<task>/<rewards>_seed<S>; an existing run is resumed,
# so the script can be re-run after an interruption. Tune budgets with the env vars below.
# The binary: LCAGENT_BIN (default build/lcagent; scripts/lib.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
OUT=${1:-out/agent}
SEEDS=${2:-"0 1 2"}
ONLY=${ONLY:-all}   # all, grasp, stack, triple
GRASP_STEPS=${GRASP_STEPS:-5000}
STACK_STEPS=${STACK_STEPS:-20000}
STACK_BASELINE_STEPS=${STACK_BASELINE_STEPS:-20000}
TRIPLE_STEPS=${TRIPLE_STEPS:-60000}
TRIPLE_BASELINE_STEPS=${TRIPLE_BASELINE_STEPS:-60000}
EXTRA=${EXTRA:-}

run() {  # run TASK_DIR REWARDS SEED STEPS TASK TARGET
  local dir="$OUT/$1/$2_seed$3" attempt
  lcagent_need_bin
  mkdir -p "$OUT/$1"
  # A run that dies (Mesa's software rasteriser has crashed twice in ~40 VLM runs, inside
  # swrast_dri.so) is resumed from its last checkpoint: it loses at most the round in flight.
  for attempt in 1 2 3; do
    if [[ -f "$dir/config.json" ]]; then
      "$LCAGENT_BIN" train --resume "$dir" --steps "$4" --quiet --json > "$dir.json" && break
    else
      "$LCAGENT_BIN" train --task "$5" --rewards "$2" --seed "$3" --steps "$4" --target-success "$6" \
        --out "$dir" --quiet --json $EXTRA > "$dir.json" && break
    fi
    echo "$dir: attempt $attempt failed (exit $?); resuming" >&2
    [[ $attempt == 3 ]] && return 1
  done
  echo "$dir: $("$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); f=j["final"]; print(f["env_steps"], "steps, success", f["eval_success"], ",", round(j["session_seconds"]), "s")' "$dir.json")"
}

if [[ $ONLY == all || $ONLY == stack ]]; then
  for s in $SEEDS; do run stack_red_on_blue vlm "$s" "$STACK_STEPS" "Stack the red object on the blue object" 0.9; done
  for s in $SEEDS; do run stack_red_on_blue env "$s" "$STACK_BASELINE_STEPS" "Stack the red object on the blue object" 0.9; done
fi
if [[ $ONLY == all || $ONLY == grasp ]]; then
  for s in $SEEDS; do
    run grasp_red vlm "$s" "$GRASP_STEPS" "Grasp the red object" 0.9
    run grasp_red env "$s" "$GRASP_STEPS" "Grasp the red object" 0.9
  done
fi
if [[ $ONLY == all || $ONLY == triple ]]; then
  for s in $SEEDS; do run triple_stack vlm "$s" "$TRIPLE_STEPS" "Stack all three objects" 0.5; done
  for s in $SEEDS; do run triple_stack env "$s" "$TRIPLE_BASELINE_STEPS" "Stack all three objects" 0.5; done
fi
"$PY" scripts/plot_agent_results.py "$OUT"
