#!/usr/bin/env bash
# Skills and the scheduler (issue 16): skills trained with 3 seeds, then every command of the
# issue scheduled from 100 seeded starts, open-loop and closed-loop, and the task-trained policies
# of `lcagent train` on the same commands and starts as the reference; then the tables.
#   usage: scripts/skills_results.sh [OUT_DIR] [SEEDS]
#   e.g.   scripts/skills_results.sh out/skills "0 1 2"
# The first call copies the binary (LCAGENT_BIN, default build/lcagent) and assets/ into OUT_DIR/bin
# and records the commit (lcagent_pin, scripts/lib.sh), so every result comes from one binary; what
# exists is skipped and a killed training resumes, so the script picks up where the last session
# stopped. Jobs run one at a time (each uses both cores).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
OUT=${1:-out/skills}
SEEDS=${2:-"0 1 2"}
SKILL_STEPS=${SKILL_STEPS:-20000}
EPISODES=${EPISODES:-100}
RUN_SEED=${RUN_SEED:-7000001}     # lcagent run's and lcagent eval's default: the same starts
STACK_STEPS=${STACK_STEPS:-6000}  # reference task runs (stop at 95% greedy success)
LONG_STEPS=${LONG_STEPS:-12000}    # reference runs of Triple Stack and the compositions (stop at 90%)
ONLY=${ONLY:-all}                  # all, skills, run, reference

lcagent_pin "$OUT"

COMMANDS=("Stack the red object on the green object" "Stack the red object on the blue object"
          "Stack the green object on the red object" "Stack the green object on the blue object"
          "Stack the blue object on the red object" "Stack the blue object on the green object"
          "Stack all three objects"
          "Stack the red object on the blue object and then the green object on the red object"
          "Stack the blue object on the green object and then the red object on the blue object"
          "Put the green block onto the blue block" "Build a tower of all three blocks")
# A command's files are OUT/run/seed<S>/<slug>_{open,closed}.json and OUT/reference/<slug>_seed<S>*,
# <slug> the C++ code's (lcagent_slug: TaskSlug, e.g. stack_red_on_green). An OUT_DIR begun before
# scripts/lib.sh named them with this script's own slug of then (lower case, each run of non-letters
# one '_': stack_the_red_object_on_the_green_object) and keeps those names, so that it resumes
# instead of starting over (plot_skills.py reads either: it finds a command's file by its content).
if compgen -G "$OUT/run/seed*/*_the_*.json" > /dev/null || compgen -G "$OUT/reference/*_the_*" > /dev/null; then
  slug() { echo "$1" | tr 'A-Z' 'a-z' | sed 's/[^a-z]\+/_/g; s/^_//; s/_$//'; }
else
  slug() { lcagent_slug "$1"; }
fi
# The scheduler's step budget for a command (plan length x 5, + 3 x 5 closed-loop), for the reference.
budget() { local n; n=$("$LCAGENT_BIN" plan "$1" --json 2>/dev/null | "$PY" -c 'import json,sys; print(len(json.load(sys.stdin)["subgoals"]))'); echo $((n * 5 + $2 * 15)); }

train_skills() {
  local seed=$1 dir="$OUT/skills/seed$1"
  [[ -f $dir.json ]] && return 0
  mkdir -p "$OUT/skills"
  if [[ -f $dir/config.json ]]; then
    "$LCAGENT_BIN" train-skills --resume "$dir" --steps "$SKILL_STEPS" --quiet --json > "$dir.json.tmp"
  else
    "$LCAGENT_BIN" train-skills --out "$dir" --seed "$seed" --steps "$SKILL_STEPS" --quiet --json > "$dir.json.tmp"
  fi
  mv "$dir.json.tmp" "$dir.json"
  echo "skills seed $seed: $("$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j["env_steps"], "steps, mean", j["mean_success"], "min", j["min_success"])' "$dir.json")"
}

schedule() {
  local seed=$1 dir="$OUT/run/seed$1" c mode flag f
  mkdir -p "$dir"
  for c in "${COMMANDS[@]}"; do
    for mode in open closed; do
      f="$dir/$(slug "$c")_$mode.json"
      [[ -f $f ]] && continue
      flag=(); [[ $mode == closed ]] && flag=(--recover)
      "$LCAGENT_BIN" run --skills "$OUT/skills/seed$seed" "$c" --episodes "$EPISODES" --seed "$RUN_SEED" "${flag[@]}" \
        --quiet --json > "$f.tmp"
      mv "$f.tmp" "$f"
      echo "run seed $seed $mode: $c: $("$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j["success"], j["failures"])' "$f")"
    done
  done
}

reference() {
  local seed=$1 c dir steps target mode f
  for c in "${COMMANDS[@]:0:9}"; do
    dir="$OUT/reference/$(slug "$c")_seed$seed"
    mkdir -p "$OUT/reference"
    if [[ ! -f $dir.json ]]; then
      steps=$STACK_STEPS; target=0.95
      [[ $c == *three* || $c == *"and then"* ]] && { steps=$LONG_STEPS; target=0.9; }
      if [[ -f $dir/config.json ]]; then
        "$LCAGENT_BIN" train --resume "$dir" --steps "$steps" --quiet --json > "$dir.json.tmp"
      else
        "$LCAGENT_BIN" train --task "$c" --seed "$seed" --steps "$steps" --target-success "$target" --out "$dir" --quiet --json > "$dir.json.tmp"
      fi
      mv "$dir.json.tmp" "$dir.json"
    fi
    for mode in open closed; do
      f="$dir.eval_$mode.json"
      [[ -f $f ]] && continue
      "$LCAGENT_BIN" eval "$dir" --episodes "$EPISODES" --seed "$RUN_SEED" --horizon "$(budget "$c" $([[ $mode == closed ]] && echo 1 || echo 0))" \
        --json > "$f.tmp" 2>/dev/null
      mv "$f.tmp" "$f"
    done
    echo "reference seed $seed: $c: $("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["success"])' "$dir.eval_open.json")"
  done
}

# Skills of every seed first (the per-skill table), then the scheduler on the first seed's skills,
# the reference task runs, and the scheduler on the other seeds' skills.
first=${SEEDS%% *}
for s in $SEEDS; do
  if [[ $ONLY == all || $ONLY == skills ]]; then train_skills "$s"; fi
done
if [[ $ONLY == all || $ONLY == run ]]; then schedule "$first"; fi
if [[ $ONLY == all || $ONLY == reference ]]; then reference 0; fi
for s in $SEEDS; do
  [[ $s == "$first" ]] && continue
  if [[ $ONLY == all || $ONLY == run ]]; then schedule "$s"; fi
done
"$PY" scripts/plot_skills.py "$OUT" || echo "skills_results: plot_skills.py failed" >&2
