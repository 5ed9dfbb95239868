#!/usr/bin/python3
"""Plots and tables of the agent's results from the runs' metrics.csv files.

usage: plot_agent_results.py OUT_DIR
Reads OUT_DIR/<task>/<rewards>_seed<S>/metrics.csv (written by `lcagent train`), writes
OUT_DIR/<task>.png (greedy success against env steps: one thin line per seed, ending at that run's
last row, where it stopped at its target success or its budget; the mean over seeds and a min..max
band, drawn only over the env steps where every seed still has data),
OUT_DIR/summary.csv and OUT_DIR/summary.md (steps to 50% / 90% per run, mean, wall-clock), and
OUT_DIR/sparseness.png (the paper's figure: sparseness against env steps to 50% success, log-log).
No run's last value is carried to the right of its last row.
"""
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

# Sparseness of the tasks (env steps of a uniform random policy per success), measured with
# `lcagent sparseness` (README, Environment section).
SPARSENESS = {"grasp_red": 25.6, "stack_red_on_blue": 1316.0, "triple_stack": 2.25e5}
TITLES = {"grasp_red": "Grasp the red object", "stack_red_on_blue": "Stack the red object on the blue object",
          "triple_stack": "Stack all three objects"}
LABELS = {"vlm": "ours (VLM sub-goal rewards)", "env": "baseline (env reward only)", "oracle": "oracle sub-goal rewards"}
COLORS = {"vlm": "tab:blue", "env": "tab:red", "oracle": "tab:green"}


def read_run(path):
    """A run's metrics.csv rows (runs.read_metrics), with eval_success and wall_s as float."""
    rows = runs.read_metrics(path)
    for r in rows:
        r["eval_success"], r["wall_s"] = float(r["eval_success"]), float(r["wall_s"])
    return rows


def at(rows, x):
    """The run's greedy success at env step X: that of its last row at or before X (X must not be past
    the run's last row: a stopped run has no value there)."""
    assert x <= rows[-1]["env_steps"], (x, rows[-1]["env_steps"])
    value = rows[0]["eval_success"]
    for r in rows:
        if r["env_steps"] <= x:
            value = r["eval_success"]
    return value


def main(out):
    summary = []
    tasks = sorted(d for d in os.listdir(out) if os.path.isdir(os.path.join(out, d)))
    for task in tasks:
        by_rewards = {}
        for rewards, seed, path in runs.seed_runs(os.path.join(out, task)):
            rows = read_run(path)
            if len(rows) < 2:
                continue
            by_rewards.setdefault(rewards, {})[seed] = rows
            last = rows[-1]
            summary.append({"task": task, "rewards": rewards, "seed": seed, "env_steps": last["env_steps"],
                            "final_success": last["eval_success"], "steps_to_50": runs.steps_to(rows, 0.5),
                            "steps_to_90": runs.steps_to(rows, 0.9), "env_rewards": last["env_rewards"],
                            "subgoal_rewards": last["subgoal_rewards"], "reward_precision": last["reward_precision"],
                            "wall_s": round(last["wall_s"], 1)})
        if not by_rewards:
            continue
        fig, ax = plt.subplots(figsize=(7.2, 4.8))
        for rewards, by_seed in sorted(by_rewards.items()):
            color = COLORS.get(rewards)
            # One thin line per seed, ending at its last row (a dot): a run that stopped at its
            # target success (or its budget) has no value to the right of it.
            for rows in by_seed.values():
                ax.plot([r["env_steps"] for r in rows], [r["eval_success"] for r in rows], "-", color=color,
                        lw=0.7, alpha=0.45)
                ax.plot([rows[-1]["env_steps"]], [rows[-1]["eval_success"]], "o", color=color, ms=3.5, alpha=0.7)
            # Mean and min..max band only where every seed still has data (up to the first seed to stop).
            common = min(r[-1]["env_steps"] for r in by_seed.values())
            xs = sorted({row["env_steps"] for r in by_seed.values() for row in r if row["env_steps"] <= common})
            ys = [[at(r, x) for r in by_seed.values()] for x in xs]
            mean = [sum(v) / len(v) for v in ys]
            ax.plot(xs, mean, color=color, lw=2,
                    label=f"{LABELS.get(rewards, rewards)}: mean of {len(by_seed)} seeds")
            ax.fill_between(xs, [min(v) for v in ys], [max(v) for v in ys], color=color, alpha=0.15)
        ax.plot([], [], "-", color="gray", lw=0.7, alpha=0.6, marker="o", ms=3.5,
                label="one seed; its line ends (dot) where the run stopped")
        ax.fill_between([], [], [], color="gray", alpha=0.2, label="band: min..max over the seeds")
        ax.set_xlabel("env steps (environment interactions)")
        ax.set_ylabel("greedy success rate (fraction of evaluation starts solved)")
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"{TITLES.get(task, task)}: greedy success against env steps\n"
                     "thick line and band: mean and min..max over seeds, drawn while every seed still runs",
                     fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"{task}.png"), dpi=110)
        plt.close(fig)
    if not summary:
        print("no runs found under", out)
        return
    keys = list(summary[0].keys())
    with open(os.path.join(out, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(summary)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("| task | rewards | seeds | steps to 50% (mean) | steps to 90% (mean) | final success (mean) | "
                "env rewards (mean) | wall s (mean) |\n|---|---|---|---|---|---|---|---|\n")
        groups = {}
        for r in summary:
            groups.setdefault((r["task"], r["rewards"]), []).append(r)
        for (task, rewards), rs in sorted(groups.items()):
            def mean_of(k):
                v = [r[k] for r in rs if r[k] is not None]
                if len(v) < len(rs):
                    return f"not reached in {len(rs) - len(v)} of {len(rs)}" + (f"; {sum(v) / len(v):.0f}" if v else "")
                return f"{sum(v) / len(v):.0f} ({min(v)}..{max(v)})"
            f.write(f"| {TITLES.get(task, task)} | {rewards} | {len(rs)} | {mean_of('steps_to_50')} | "
                    f"{mean_of('steps_to_90')} | {sum(r['final_success'] for r in rs) / len(rs):.2f} | "
                    f"{sum(r['env_rewards'] for r in rs) / len(rs):.0f} | {sum(r['wall_s'] for r in rs) / len(rs):.0f} |\n")
    # The paper's sparseness figure.
    fig, ax = plt.subplots(figsize=(6.2, 4.6))
    for rewards in ("vlm", "env"):
        pts = []
        for task, sp in SPARSENESS.items():
            v = [r["steps_to_50"] for r in summary if r["task"] == task and r["rewards"] == rewards]
            if v and all(x is not None for x in v):
                pts.append((sp, sum(v) / len(v), min(v), max(v)))
        if pts:
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts],
                        yerr=[[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]], marker="o",
                        color=COLORS[rewards], label=LABELS[rewards], capsize=3)
    lo, hi = 10, 1e6
    ax.plot([lo, hi], [lo, hi], "k:", lw=0.8, label="steps = sparseness")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("task sparseness (env steps per success of a random policy)")
    ax.set_ylabel("env steps to 50% greedy success")
    ax.set_title("Env steps to learn a task (50% greedy success) against how sparse its reward is\n"
                 "points: mean over seeds, error bars: min..max over seeds\n"
                 "(a task where some seed never reached 50% is left out)", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sparseness.png"), dpi=110)
    plt.close(fig)
    print(open(os.path.join(out, "summary.md")).read())


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/agent")
