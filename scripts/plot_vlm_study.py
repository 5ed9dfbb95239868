#!/usr/bin/python3
"""The VLM data-size study's figure from its CSV, with extra training recipes as separate points.

usage: plot_vlm_study.py STUDY_CSV OUT_PNG [RECIPES_CSV]
STUDY_CSV: rows size,epochs,precision,recall,... (`lcagent vlm-study`'s study.csv).
RECIPES_CSV (optional): rows label,size,epochs,precision,recall: the same held-out set, other recipes
(e.g. longer training at 1,000 pairs); drawn one row each in a second panel, their range beside the curve.
The targets set for 1,000 pairs (precision >= 0.99, recall >= 0.95) are drawn as dotted lines (blue:
precision 0.99, orange: recall 0.95, gray: 1,000 pairs), with the band above 0.99 lightly shaded.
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
    recipes = []
    if len(sys.argv) == 4:
        with open(sys.argv[3]) as f:
            recipes = list(csv.DictReader(f))
    sizes = [int(r["size"]) for r in rows]
    if recipes:
        fig, (ax, rx) = plt.subplots(1, 2, figsize=(14, 1.2 + max(4.5, 0.32 * len(recipes))),
                                     gridspec_kw={"width_ratios": [1, 1.15]})
    else:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(sizes, [float(r["precision"]) for r in rows], "o-", color="tab:blue", label="precision (study recipe)")
    ax.plot(sizes, [float(r["recall"]) for r in rows], "s-", color="tab:orange", label="recall (study recipe)")
    ax.axhspan(0.99, 1.0, xmin=0, xmax=1, color="tab:green", alpha=0.08, label="shaded: 0.99 and above (meets the precision target)")
    ax.axhline(0.99, color="tab:blue", ls=":", lw=1, label="dotted: precision target 0.99")
    ax.axhline(0.95, color="tab:orange", ls=":", lw=1, label="dotted: recall target 0.95")
    ax.axvline(1000, color="gray", ls=":", lw=1, label="dotted: 1,000 pairs, where the targets apply")
    if recipes:
        # The spread of the other recipes at their size, as one bar per measure beside the curve.
        for key, color, dx in (("precision", "tab:blue", 1.12), ("recall", "tab:orange", 1.24)):
            by_size = {}
            for r in recipes:
                by_size.setdefault(int(r["size"]), []).append(float(r[key]))
            for n, values in by_size.items():
                ax.plot([n * dx] * 2, [min(values), max(values)], "-", color=color, lw=3, alpha=0.6)
        ax.plot([], [], "-", color="gray", lw=3, alpha=0.6,
                label=f"bar: min..max of the {len(recipes)} recipes on the right\n(blue: precision, orange: recall)")
    ax.set_xscale("log")
    ax.set_xlabel("training pairs (renders, each labelled with all 9 captions)")
    ax.set_ylabel("held-out precision / recall (fraction)\nscore threshold gamma 0.8")
    ax.set_title("VLM caption detector: precision and recall against\ntraining-set size, on 2,000 held-out renders\n"
                 "dotted: targets for 1,000 pairs (precision 0.99, recall 0.95)")
    ax.title.set_fontsize(9)
    ax.set_ylim(min(0.7, min(float(r["recall"]) for r in rows) - 0.02), 1.005)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    if recipes:
        ys = list(range(len(recipes)))[::-1]
        rx.plot([float(r["precision"]) for r in recipes], ys, "o", color="tab:blue", label="precision")
        rx.plot([float(r["recall"]) for r in recipes], ys, "s", color="tab:orange", label="recall")
        rx.axvline(0.99, color="tab:blue", ls=":", lw=1, label="precision target 0.99")
        rx.axvline(0.95, color="tab:orange", ls=":", lw=1, label="recall target 0.95")
        rx.set_yticks(ys)
        rx.set_yticklabels([r["label"] for r in recipes], fontsize=7)
        rx.set_xlim(min(0.94, min(float(r["recall"]) for r in recipes) - 0.005), 1.0)
        rx.set_xlabel("held-out precision / recall (fraction)\nscore threshold gamma 0.8")
        at = {int(r["size"]) for r in recipes}
        rx.set_title("other training recipes" + (f" at {at.pop():,} pairs" if len(at) == 1 else "")
                     + ", same held-out set\n"
                     "dotted: precision target 0.99, recall target 0.95", fontsize=9)
        rx.grid(True, axis="x", alpha=0.3)
        rx.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
