#!/usr/bin/env bash
# The paper's VLM data-size study (appendix "Finetuning CLIP on in-domain Data"), as a script over
# the lcagent commands: renders a fixed held-out set and one training set, trains the VLM on the
# first N samples for each size, and writes precision/recall at gamma = 0.8 to a CSV and a PNG.
#   usage: scripts/vlm_study.sh [OUT_DIR] [SIZES] [HELDOUT] [EPOCHS]
#   e.g.   scripts/vlm_study.sh out/vlm_study 100,300,1000,3000,10000 2000 40
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/vlm_study}
SIZES=${2:-100,300,1000,3000,10000}
HELDOUT=${3:-2000}
EPOCHS=${4:-40}
BIN=${LCAGENT_BIN:-build/lcagent}
export EGL_PLATFORM=${EGL_PLATFORM:-surfaceless}
mkdir -p "$OUT"
MAX=$(echo "$SIZES" | tr ',' '\n' | sort -n | tail -1)
# Held-out renders (seed 101) are never used for training (seed 7).
[ -f "$OUT/heldout_$HELDOUT.h5" ] || "$BIN" vlm-data --pairs "$HELDOUT" --seed 101 --out "$OUT/heldout_$HELDOUT.h5"
[ -f "$OUT/train_$MAX.h5" ] || "$BIN" vlm-data --pairs "$MAX" --seed 7 --out "$OUT/train_$MAX.h5"
echo "size,precision,recall,heldout_samples,train_samples_per_s,seconds" > "$OUT/study.csv"
echo "size,caption,tp,fp,fn,tn,precision,recall" > "$OUT/study_per_caption.csv"
for n in $(echo "$SIZES" | tr ',' ' '); do
  start=$(date +%s)
  "$BIN" vlm-train --data "$OUT/train_$MAX.h5" --limit "$n" --eval "$OUT/heldout_$HELDOUT.h5" \
      --epochs "$EPOCHS" --eval-every "${EVAL_EVERY:-10}" --seed 0 --out "$OUT/model_$n" --json > "$OUT/train_$n.json"
  secs=$(( $(date +%s) - start ))
  python3 - "$OUT" "$n" "$secs" <<'PY'
import json, sys
out, n, secs = sys.argv[1], sys.argv[2], sys.argv[3]
j = json.load(open(f"{out}/train_{n}.json"))
with open(f"{out}/study.csv", "a") as f:
    f.write(f"{n},{j['precision']:.4f},{j['recall']:.4f},{j['heldout_samples']},{j['train_samples_per_s']:.1f},{secs}\n")
with open(f"{out}/study_per_caption.csv", "a") as f:
    for c in j["per_caption"]:
        f.write(f"{n},\"{c['caption']}\",{c['tp']},{c['fp']},{c['fn']},{c['tn']},{c['precision']:.4f},{c['recall']:.4f}\n")
print(f"size {n}: precision {j['precision']:.3f} recall {j['recall']:.3f} ({secs} s)")
PY
done
/usr/bin/python3 scripts/plot_vlm_study.py "$OUT/study.csv" "$OUT/study.png"
echo "wrote $OUT/study.csv, $OUT/study_per_caption.csv, $OUT/study.png"
