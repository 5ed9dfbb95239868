#!/usr/bin/env bash
# The paper's VLM data-size study (appendix "Finetuning CLIP on in-domain Data"), as a script over
# the lcagent commands: renders a fixed held-out set and one training set, trains the VLM on the
# first N samples for each size, and writes precision/recall at gamma = 0.8 to a CSV and a PNG.
#   usage: scripts/vlm_study.sh [OUT_DIR] [SIZES] [HELDOUT] [EPOCHS]
#   e.g.   scripts/vlm_study.sh out/vlm_study 100,300,1000,3000,10000 2000 40
# Every size trains for at least EPOCHS epochs and at least SAMPLES_SEEN (default 40,000) samples,
# so small sets are not starved of gradient steps; the held-out set is scored 4 times per run.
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
echo "size,epochs,precision,recall,heldout_samples,train_samples_per_s,seconds" > "$OUT/study.csv"
echo "size,caption,tp,fp,fn,tn,precision,recall" > "$OUT/study_per_caption.csv"
SAMPLES_SEEN=${SAMPLES_SEEN:-40000}
for n in $(echo "$SIZES" | tr ',' ' '); do
  start=$(date +%s)
  epochs=$(( (SAMPLES_SEEN + n - 1) / n ))
  (( epochs < EPOCHS )) && epochs=$EPOCHS
  every=$(( epochs / 4 > 0 ? epochs / 4 : 1 ))
  "$BIN" vlm-train --data "$OUT/train_$MAX.h5" --limit "$n" --eval "$OUT/heldout_$HELDOUT.h5" \
      --epochs "$epochs" --eval-every "$every" --seed 0 --out "$OUT/model_$n" --json > "$OUT/train_$n.json"
  secs=$(( $(date +%s) - start ))
  python3 - "$OUT" "$n" "$secs" "$epochs" <<'PY'
import json, sys
out, n, secs, epochs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
j = json.load(open(f"{out}/train_{n}.json"))
with open(f"{out}/study.csv", "a") as f:
    f.write(f"{n},{epochs},{j['precision']:.4f},{j['recall']:.4f},{j['heldout_samples']},{j['train_samples_per_s']:.1f},{secs}\n")
with open(f"{out}/study_per_caption.csv", "a") as f:
    for c in j["per_caption"]:
        f.write(f"{n},\"{c['caption']}\",{c['tp']},{c['fp']},{c['fn']},{c['tn']},{c['precision']:.4f},{c['recall']:.4f}\n")
print(f"size {n}: precision {j['precision']:.3f} recall {j['recall']:.3f} ({secs} s)")
PY
done
/usr/bin/python3 scripts/plot_vlm_study.py "$OUT/study.csv" "$OUT/study.png"
echo "wrote $OUT/study.csv, $OUT/study_per_caption.csv, $OUT/study.png"
