#!/usr/bin/python3
"""The VLM data-size study's figure from its CSV, with extra training recipes as separate points.

usage: plot_vlm_study.py STUDY_CSV OUT_PNG [RECIPES_CSV]
STUDY_CSV: rows size,epochs,precision,recall,... (`lcagent vlm-study`'s study.csv, or docs/vlm_study.csv,
which adds the 10,000-pair point trained by `lcagent vlm-train` with the same recipe).
RECIPES_CSV (optional): rows label,size,epochs,precision,recall: the same held-out set, other recipes
(e.g. longer training at 1,000 pairs); drawn as markers beside the curve.
The issue's target at 1,000 pairs (precision >= 0.99, recall >= 0.95) is drawn as a shaded box.
"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        rows = sorted(csv.DictReader(f), key=lambda r: int(r["size"]))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    sizes = [int(r["size"]) for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(sizes, [float(r["precision"]) for r in rows], "o-", color="tab:blue", label="precision (study recipe)")
    ax.plot(sizes, [float(r["recall"]) for r in rows], "s-", color="tab:orange", label="recall (study recipe)")
    if len(sys.argv) == 4:
        with open(sys.argv[3]) as f:
            markers = ["^", "v", "D", "P", "X"]
            for i, r in enumerate(csv.DictReader(f)):
                n = int(r["size"]) * (1.08 + 0.08 * i)  # nudge right of the curve's point
                m = markers[i % len(markers)]
                ax.plot([n], [float(r["precision"])], m, color="tab:blue", mfc="white", ms=8)
                ax.plot([n], [float(r["recall"])], m, color="tab:orange", mfc="white", ms=8,
                        label=f'{r["label"]} (P, R)')
    ax.axhspan(0.99, 1.0, xmin=0, xmax=1, color="tab:green", alpha=0.08)
    ax.axhline(0.99, color="tab:blue", ls=":", lw=1)
    ax.axhline(0.95, color="tab:orange", ls=":", lw=1)
    ax.axvline(1000, color="gray", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("training pairs (renders, each labelled with all 9 captions)")
    ax.set_ylabel("held-out precision / recall at gamma 0.8")
    ax.set_title("VLM data-size study (2,000 held-out renders; dotted: the issue's targets at 1,000 pairs)")
    ax.title.set_fontsize(9)
    ax.set_ylim(min(0.7, min(float(r["recall"]) for r in rows) - 0.02), 1.005)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
