#!/usr/bin/python3
"""The learning curve of one run: greedy success and the rewards seen, against env steps.

    usage: scripts/plot_run.py RUN_DIR [OUT.png]     (default OUT: RUN_DIR/learning_curve.png)

Reads RUN_DIR/metrics.csv (lcagent train or train-skills) and plan.json or skills.json beside it
for the title. A skill run's panel shows the mean and the worst skill's success.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402


def main(argv):
    if len(argv) not in (2, 3):
        sys.exit(__doc__.strip())
    run = argv[1]
    out = argv[2] if len(argv) == 3 else os.path.join(run, "learning_curve.png")
    if not plot(run, out):
        sys.exit(f"plot_run: {run}/metrics.csv has no rounds yet; nothing to plot")
    print(f"plot_run: {out}")


def plot(run, out):
    """Draws the run's curves into OUT (a PNG); False when metrics.csv has no rows yet. The report
    writer (report.py) calls it for every run it shows."""
    rows = runs.read_metrics(os.path.join(run, "metrics.csv"))
    if not rows:
        return False
    steps = [r["env_steps"] for r in rows]
    title = os.path.basename(os.path.normpath(run))
    plan = os.path.join(run, "plan.json")
    if os.path.exists(plan):
        with open(plan) as f:
            title = json.load(f)["task"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    # Rounds that were not evaluated (--eval-every) have no success figures (nan): left out.
    def success_curve(key):
        kept = [r for r in rows if not math.isnan(r[key])]
        return [r["env_steps"] for r in kept], [r[key] for r in kept]

    if "eval_success" in rows[0]:
        ax1.plot(*success_curve("eval_success"), marker="o", label="greedy success")
    else:
        ax1.plot(*success_curve("mean_success"), marker="o", label="mean over the skills")
        ax1.plot(*success_curve("min_success"), marker=".", linestyle="--", label="worst skill")
        title = "skills: " + title
    ax1.set_ylim(-0.02, 1.02)
    ax1.set_xlabel("training env steps")
    ax1.set_ylabel("greedy success on the evaluation starts (fraction)")
    ax1.set_title("success after each round")
    ax1.grid(alpha=0.3)
    ax1.legend()
    ax2.plot(steps, [r["env_rewards"] for r in rows], label="env rewards (task solved)")
    ax2.plot(steps, [r["subgoal_rewards"] for r in rows], label="sub-goal rewards (VLM detections)")
    ax2.set_xlabel("training env steps")
    ax2.set_ylabel("rewards seen so far (episodes / detections)")
    ax2.set_title("rewards found by exploration")
    ax2.grid(alpha=0.3)
    ax2.legend()
    fig.suptitle(f"{title} ({run})")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


if __name__ == "__main__":
    main(sys.argv)
