#!/usr/bin/env python3
"""Plots the VLM data-size study: precision and recall at gamma = 0.8 against dataset size (log x)."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path: str, png_path: str) -> None:
    rows = list(csv.DictReader(open(csv_path)))
    sizes = [int(r["size"]) for r in rows]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(sizes, [float(r["precision"]) for r in rows], "o-", label="precision")
    ax.plot(sizes, [float(r["recall"]) for r in rows], "s-", label="recall")
    ax.set_xscale("log")
    ax.set_xlabel("image-caption pairs used for training")
    ax.set_ylabel("held-out score at $\\gamma$ = 0.8")
    ax.set_title("VLM vs dataset size (%s held-out renders)" % rows[0]["heldout_samples"], fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
