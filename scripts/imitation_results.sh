#!/usr/bin/env bash
# Imitation from video (issue 17): N demonstrations by the hand and the same N by the tool (random
# commands among the two-object stacks, Triple Stack and the two compositions; random starts), each
# read by the VLM and reproduced by the skills from a new start; then the tables.
#   usage: scripts/imitation_results.sh OUT_DIR SKILLS_DIR LABEL [N [FIRST]]
#   e.g.   scripts/imitation_results.sh out/imitation out/skills/skills/seed0 embedded 50
# Demonstrations FIRST .. FIRST+N-1 (FIRST default 0: demonstration i has its own command and
# starts, so FIRST=50 gives 50 others). Environment:
#   EMBODIMENTS  who demonstrates, in order (default "hand tool"; "gripper" is the second
#                held-out look, on which reading settings are chosen before the hand is measured)
#   LOOP         closed (default) or open: the scheduler that reproduces; the open-loop readings
#                go to LABEL-open, so both sit side by side
#   DEMOS_ONLY   1: write the demonstrations only (they do not depend on the VLM), no reading
#   IMITATE_ARGS more flags for `lcagent imitate` (e.g. "--gamma 0.7"); name the LABEL after them
# The first call copies the binary (LCAGENT_BIN, default build/lcagent) and assets/ into OUT_DIR/bin
# and records the commit (lcagent_pin, scripts/lib.sh); demos and readings that exist are kept, so
# the script picks up where it stopped. LABEL names one skills directory's readings (e.g. one per
# VLM), so several can be compared in one OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
OUT=${1:?usage: imitation_results.sh OUT_DIR SKILLS_DIR LABEL [N [FIRST]]}
SKILLS=${2:?skills directory}
LABEL=${3:?label}
N=${4:-50}
FIRST=${5:-0}
EMBODIMENTS=${EMBODIMENTS:-hand tool}
LOOP=${LOOP:-closed}
read -r -a EXTRA <<< "${IMITATE_ARGS:-}"
case $LOOP in
  closed) LOOP_FLAG=() ;;
  open) LOOP_FLAG=(--open-loop); LABEL=$LABEL-open ;;
  *) echo "imitation_results.sh: LOOP must be closed or open, got '$LOOP'" >&2; exit 2 ;;
esac
lcagent_pin "$OUT"

# Demonstration i: command and start drawn from i alone (Python's random, seed 17 + i).
mapfile -t CMDS < <("$PY" - "$((FIRST + N))" <<'PYEOF'
import random, sys
commands = ["Stack the red object on the green object", "Stack the red object on the blue object",
            "Stack the green object on the red object", "Stack the green object on the blue object",
            "Stack the blue object on the red object", "Stack the blue object on the green object",
            "Stack all three objects",
            "Stack the red object on the blue object and then the green object on the red object",
            "Stack the blue object on the green object and then the red object on the blue object"]
for i in range(int(sys.argv[1])):
    print(random.Random(17 + i).choice(commands))
PYEOF
)
for emb in $EMBODIMENTS; do
  mkdir -p "$OUT/demos/$emb" "$OUT/read/$LABEL/$emb"
  for ((i = FIRST; i < FIRST + N; i++)); do
    demo="$OUT/demos/$emb/demo$(printf %02d "$i").mp4"
    if [[ ! -f ${demo%.mp4}.json ]]; then
      "$LCAGENT_BIN" demo-video --command "${CMDS[$i]}" --embodiment "$emb" --seed $((6000000 + i)) --out "$demo" --quiet \
        > /dev/null || echo "$demo: the expert failed (kept, solved false)" >&2
    fi
    [[ ${DEMOS_ONLY:-0} == 1 ]] && continue
    read_json="$OUT/read/$LABEL/$emb/demo$(printf %02d "$i").json"
    [[ -f $read_json ]] && continue
    # A refusal (no caption read, a sequence that cannot be executed) is a result too: kept as {"error": ...}.
    if ! "$LCAGENT_BIN" imitate --skills "$SKILLS" --video "$demo" --seed $((9000000 + i)) "${LOOP_FLAG[@]}" "${EXTRA[@]}" \
        --json --log-frames --quiet \
        > "$read_json.tmp" 2> "$read_json.err"; then
      "$PY" -c 'import json,sys; print(json.dumps({"error": open(sys.argv[1]).read().strip()}))' "$read_json.err" > "$read_json.tmp"
    fi
    rm -f "$read_json.err"
    mv "$read_json.tmp" "$read_json"
    echo "$emb $i: $("$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j.get("error") or (j["sequence"], j["matched"]))' "$read_json")"
  done
done
[[ ${DEMOS_ONLY:-0} == 1 ]] || "$PY" scripts/imitation_report.py "$OUT" "$LABEL" "$FIRST:$((FIRST + N))"
