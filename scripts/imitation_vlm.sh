#!/usr/bin/env bash
# The VLM and skills that read held-out demonstrators (docs/imitation.md, "What was tried"): data,
# held-out data, VLM training, skills trained with that VLM. Each step is skipped when done and a
# killed training resumes, so the script picks up where it stopped.
#   usage: scripts/imitation_vlm.sh OUT_DIR [PAIRS EPOCHS [VLM-DATA FLAGS...]]
#   e.g.   scripts/imitation_vlm.sh out/holders                      # the shipped `holders` VLM:
#          9000 pairs, 20 epochs, --variety --holders 0.5
#          scripts/imitation_vlm.sh out/clear 12000 15 --variety --holders 0.5 --in-motion 0.25
# Writes OUT_DIR/vlm (the model), OUT_DIR/skills (train-skills --vlm OUT_DIR/vlm --seed 0 --steps
# 20000, or $SKILL_STEPS); then: scripts/imitation_results.sh OUT_DIR/imitation OUT_DIR/skills LABEL 50.
# The binary is pinned in OUT_DIR/bin with its commit (lcagent_pin, scripts/lib.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
OUT=${1:?usage: imitation_vlm.sh OUT_DIR [PAIRS EPOCHS [VLM-DATA FLAGS...]]}
PAIRS=${2:-9000}
EPOCHS=${3:-20}
shift $(( $# < 3 ? $# : 3 ))
FLAGS=("$@")
[[ ${#FLAGS[@]} -gt 0 ]] || FLAGS=(--variety --holders 0.5)
lcagent_pin "$OUT"
export EGL_PLATFORM=${EGL_PLATFORM:-surfaceless}
mkdir -p "$OUT/data"
if [[ ! -f $OUT/data/train.done ]]; then
  "$LCAGENT_BIN" vlm-data --pairs "$PAIRS" --seed 7 "${FLAGS[@]}" --out "$OUT/data/train.h5"
  touch "$OUT/data/train.done"
fi
if [[ ! -f $OUT/data/heldout.done ]]; then
  "$LCAGENT_BIN" vlm-data --pairs 2000 --seed 101 --out "$OUT/data/heldout_2000.h5"
  touch "$OUT/data/heldout.done"
fi
if [[ ! -f $OUT/vlm/model.safetensors ]]; then
  if [[ -d $OUT/vlm/checkpoint ]]; then
    "$LCAGENT_BIN" vlm-train --resume "$OUT/vlm"
  else
    "$LCAGENT_BIN" vlm-train --data "$OUT/data/train.h5" --eval "$OUT/data/heldout_2000.h5" --epochs "$EPOCHS" \
      --eval-every 5 --seed 0 --out "$OUT/vlm"
  fi
fi
if [[ ! -f $OUT/skills.done ]]; then
  if [[ -f $OUT/skills/config.json ]]; then
    "$LCAGENT_BIN" train-skills --resume "$OUT/skills"
  else
    "$LCAGENT_BIN" train-skills --vlm "$(cd "$OUT/vlm" && pwd)" --seed 0 --steps "${SKILL_STEPS:-20000}" --out "$OUT/skills"
  fi
  touch "$OUT/skills.done"
fi
echo "imitation_vlm.sh: the VLM is $OUT/vlm, the skills $OUT/skills; next: scripts/imitation_results.sh $OUT/imitation $OUT/skills LABEL 50"
