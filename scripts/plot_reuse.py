#!/usr/bin/python3
"""Figure and table of experience reuse over sequential tasks (issue 15) from scripts/reuse_results.sh.

usage: plot_reuse.py OUT_DIR
Reads OUT_DIR/seed<S>/{reuse,scratch}/NN_<task>/metrics.csv (and extraction.json) written by
`lcagent curriculum`; writes OUT_DIR/reuse.png (env steps to 50% and 90% greedy success per task,
with reuse against from scratch: mean over seeds, bars = min..max; a seed that did not reach the
level counts at its budget, marked) and OUT_DIR/reuse.md (the table, the greedy success of each
reused task before its first new env step, and the targets' verdicts). Only finished curricula
count (RUN/summary.json exists).
"""
import glob
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

LABELS = {"reuse": "with reuse (lifelong store)", "scratch": "from scratch"}
COLORS = {"reuse": "tab:blue", "scratch": "tab:gray"}
# A curriculum's task directory is NN_<slug of the task> (RunCurriculum); reuse_results.sh's tasks.
SHORT = {runs.slug("Stack the red object on the blue object"): "T_RB",
         runs.slug("Stack the blue object on the green object"): "T_BG",
         runs.slug("Stack the green object on the red object"): "T_GR"}


def read(run):
    rows = runs.read_metrics(os.path.join(run, "metrics.csv"))
    ex = os.path.join(run, "extraction.json")
    extraction = json.load(open(ex)) if os.path.exists(ex) else None
    first = lambda lvl: next((r["env_steps"] for r in rows if r["eval_success"] >= lvl), None)  # noqa: E731
    return {"steps_to_50": first(0.5), "steps_to_90": first(0.9), "budget": rows[-1]["env_steps"],
            "before": float(rows[0]["eval_success"]), "final": float(rows[-1]["eval_success"]),
            "wall": float(rows[-1]["wall_s"]), "extraction": extraction}


def fmt(v):
    reached = [x for x in v if x is not None]
    if len(reached) < len(v):
        return f"not reached in {len(v) - len(reached)} of {len(v)}" + (f"; {sum(reached) / len(reached):,.0f}" if reached else "")
    return f"{sum(v) / len(v):,.0f} ({min(v):,}..{max(v):,})"


def main(out):
    data = {}  # (condition, task) -> [run]
    tasks = []
    for run in sorted(glob.glob(os.path.join(out, "seed*", "*", "[0-9][0-9]_*"))):
        # Only finished curricula (summary.json written): a task still learning would count as
        # "not reached" at whatever step it is at.
        if not os.path.exists(os.path.join(run, "metrics.csv")) or \
                not os.path.exists(os.path.join(os.path.dirname(run), "summary.json")):
            continue
        cond = os.path.basename(os.path.dirname(run))
        task = os.path.basename(run)
        if task not in tasks:
            tasks.append(task)
        data.setdefault((cond, task), []).append(read(run))
    tasks.sort()
    if not data:
        print("no curriculum runs under", out)
        return
    md = ["| task | condition | seeds | greedy success before its first env step | steps to 50% | steps to 90% | "
          "final success | extracted episodes / prefixes |", "|---|---|---|---|---|---|---|---|"]
    for task in tasks:
        for cond in ("reuse", "scratch"):
            rs = data.get((cond, task), [])
            if not rs:
                continue
            ex = [r["extraction"] for r in rs if r["extraction"]]
            ex_s = (f"{sum(e['episodes'] for e in ex) / len(ex):,.0f} / {sum(e['prefixes'] for e in ex) / len(ex):,.0f}"
                    if ex else "-")
            befores = ", ".join("%.2f" % r["before"] for r in rs)
            md.append(f"| {task[3:]} ({SHORT.get(task[3:], '')}) | {cond} | {len(rs)} | "
                      f"{sum(r['before'] for r in rs) / len(rs):.2f} ({befores}) | "
                      f"{fmt([r['steps_to_50'] for r in rs])} | {fmt([r['steps_to_90'] for r in rs])} | "
                      f"{sum(r['final'] for r in rs) / len(rs):.2f} | {ex_s} |")
    # Verdicts, with a not-reached run counted at its budget (a lower bound on its steps).
    def mean90(cond, task):
        rs = data.get((cond, task), [])
        return (sum(r["steps_to_90"] if r["steps_to_90"] is not None else r["budget"] for r in rs) / len(rs)) if rs else None
    verdicts = []
    rb, gr = tasks[0] if tasks else None, tasks[-1] if tasks else None
    if rb and gr and mean90("scratch", rb) and mean90("reuse", gr) is not None:
        a, b = mean90("reuse", gr), mean90("scratch", rb)
        verdicts.append(f"- T_GR with reuse at 90% in at most a third of T_RB's steps from scratch: "
                        f"{a:,.0f} against {b:,.0f} / 3 = {b / 3:,.0f}: **{'met' if a <= b / 3 else 'not met'}** ({a / b:.2f}x)")
        before = [r["before"] for r in data.get(("reuse", gr), [])]
        verdicts.append(f"- T_GR at >= 50% greedy success before its first new env step: mean {sum(before) / len(before):.2f}: "
                        f"**{'met' if min(before) >= 0.5 else ('met on average' if sum(before) / len(before) >= 0.5 else 'not met')}**")
    for task in tasks[1:]:
        a, b = mean90("reuse", task), mean90("scratch", task)
        if a is not None and b is not None:
            verdicts.append(f"- {task[3:]}: reuse {a:,.0f} against scratch {b:,.0f} env steps to 90% (means): "
                            f"**{'ties with' if abs(a - b) < 0.05 * b else ('beats' if a < b else 'does not beat')}** its "
                            f"no-reuse run (a tie: within 5%)")
    with open(os.path.join(out, "reuse.md"), "w") as f:
        f.write("\n".join(md + [""] + verdicts) + "\n")
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.8), sharey=True)
    for ax, level in zip(axes, ("steps_to_50", "steps_to_90")):
        for k, cond in enumerate(("scratch", "reuse")):
            xs, ys, lo, hi, hollow = [], [], [], [], []
            for i, task in enumerate(tasks):
                rs = data.get((cond, task), [])
                if not rs:
                    continue
                v = [r[level] if r[level] is not None else r["budget"] for r in rs]
                xs.append(i + (k - 0.5) * 0.36)
                ys.append(sum(v) / len(v))
                lo.append(ys[-1] - min(v))
                hi.append(max(v) - ys[-1])
                hollow.append(any(r[level] is None for r in rs))
            ax.bar(xs, ys, width=0.34, color=COLORS[cond], label=LABELS[cond], yerr=[lo, hi], capsize=3,
                   hatch=None, alpha=0.9)
            for x, y, h in zip(xs, ys, hollow):
                if h:
                    ax.text(x, y, "budget", ha="center", va="bottom", fontsize=7)
        ax.set_xticks(range(len(tasks)))
        ax.set_xticklabels([SHORT.get(t[3:], t[3:]) for t in tasks])
        ax.set_title(f"env steps to {level[-2:]}% greedy success")
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("env steps (mean over seeds, bars min..max)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "reuse.png"), dpi=110)
    plt.close(fig)
    print("\n".join(md + [""] + verdicts))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/reuse")
