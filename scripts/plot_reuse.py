#!/usr/bin/python3
"""Figure and table of experience reuse over sequential tasks (issue 15) from scripts/reuse_results.sh.

usage: plot_reuse.py OUT_DIR
Reads OUT_DIR/seed<S>/{reuse,scratch}/NN_<task>/metrics.csv (and extraction.json) written by
`lcagent curriculum`; writes OUT_DIR/reuse.png (env steps to 50% and 90% greedy success per task,
with reuse against from scratch: mean over seeds, error bars = min..max over seeds; a seed that did not
reach the level counts at its budget, marked; a bar of 0, a task already at the level before its first
new env step, carries a marker and a "0") and OUT_DIR/reuse.md (the table, the greedy success of each
reused task before its first new env step, and the verdicts). Only finished curricula count
(RUN/summary.json exists).

The paper's claim (reuse learns a new task faster) is measured as env steps to 50% success, as in the
paper: the verdicts are on that figure; steps to 90% (our runs' target success) are reported beside
it. A tie: the two figures within 5% of each other, whichever is taken as the reference.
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
# What the short names stand for, in the curriculum's order (reuse_results.sh's TASKS).
SPELLED = ('T_RB = "Stack the red object on the blue object", T_BG = blue on green, T_GR = green on red, '
           "learned in that order")
TIE = 0.05  # a tie: within 5% of each other


def compare(a, b):
    """How A (with reuse) compares with B (from scratch), both env steps (fewer is faster):
    ('ties with', text) when each is within TIE of the other (|a - b| <= TIE * min(a, b): within 5% of
    either figure), else ('beats' | 'does not beat', text) with the larger figure's excess in percent of
    the smaller (so a figure that is not a tie always reads as more than 5%)."""
    def pct(x):
        return f"{x:.0%}" if x >= 0.1 else f"{x:.1%}"  # near the 5% line, enough digits to tell
    if a == b or abs(a - b) <= TIE * min(a, b):
        return "ties with", f"a tie: within {TIE:.0%} of each other"
    if a < b:
        return "beats", ("reuse needed no new env step" if a == 0 else f"from scratch took {pct((b - a) / a)} more steps")
    return "does not beat", ("from scratch needed no env step" if b == 0 else f"reuse took {pct((a - b) / b)} more steps")


def read(run):
    rows = runs.read_metrics(os.path.join(run, "metrics.csv"))
    ex = os.path.join(run, "extraction.json")
    extraction = json.load(open(ex)) if os.path.exists(ex) else None
    return {"steps_to_50": runs.steps_to(rows, 0.5), "steps_to_90": runs.steps_to(rows, 0.9),
            "budget": rows[-1]["env_steps"],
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
    # Verdicts, with a not-reached run counted at its budget (a lower bound on its steps). The paper
    # measures "learns faster" as env steps to 50% success: the verdicts are on that figure, and steps to
    # 90% (our runs' target success) are reported beside it.
    def mean_at(level, cond, task):
        rs = data.get((cond, task), [])
        if not rs:
            return None
        return sum(r[level] if r[level] is not None else r["budget"] for r in rs) / len(rs)

    def short(task):
        return SHORT.get(task[3:], task[3:])

    def missed(level, cond, task):
        n = sum(r[level] is None for r in data.get((cond, task), []))
        return f", {n} seed(s) not reached, counted at the budget" if n else ""

    verdicts = [f"Tasks: {SPELLED}. Verdicts on env steps to 50% greedy success, the paper's measure; "
                "steps to 90% (our target success) beside them. A seed that did not reach a level counts at "
                "its budget (a lower bound). A tie: within 5% of each other."]
    rb, gr = tasks[0] if tasks else None, tasks[-1] if tasks else None
    if rb and gr and rb != gr and mean_at("steps_to_50", "scratch", rb) is not None \
            and mean_at("steps_to_50", "reuse", gr) is not None:
        a, b = mean_at("steps_to_50", "reuse", gr), mean_at("steps_to_50", "scratch", rb)
        a9, b9 = mean_at("steps_to_90", "reuse", gr), mean_at("steps_to_90", "scratch", rb)
        ratio = lambda x, y: f"{x / y:.2f}x" if y else "-"  # noqa: E731
        verdicts.append(f"- {short(gr)} with reuse in at most a third of {short(rb)}'s env steps from scratch, to 50%: "
                        f"{a:,.0f} against {b:,.0f} / 3 = {b / 3:,.0f}: **{'met' if a <= b / 3 else 'not met'}** "
                        f"({ratio(a, b)}{missed('steps_to_50', 'reuse', gr)}); to 90% (ours): {a9:,.0f} against "
                        f"{b9:,.0f} / 3 = {b9 / 3:,.0f}: {'met' if a9 <= b9 / 3 else 'not met'} ({ratio(a9, b9)}"
                        f"{missed('steps_to_90', 'reuse', gr)})")
        before = [r["before"] for r in data.get(("reuse", gr), [])]
        verdicts.append(f"- {short(gr)} at >= 50% greedy success before its first new env step: mean "
                        f"{sum(before) / len(before):.2f}: "
                        f"**{'met' if min(before) >= 0.5 else ('met on average' if sum(before) / len(before) >= 0.5 else 'not met')}**")
    for task in tasks[1:]:
        a, b = mean_at("steps_to_50", "reuse", task), mean_at("steps_to_50", "scratch", task)
        if a is None or b is None:
            continue
        word, why = compare(a, b)
        a9, b9 = mean_at("steps_to_90", "reuse", task), mean_at("steps_to_90", "scratch", task)
        word9, why9 = compare(a9, b9)
        verdicts.append(f"- {short(task)}: reuse {a:,.0f} against scratch {b:,.0f} env steps to 50% (means"
                        f"{missed('steps_to_50', 'reuse', task)}{missed('steps_to_50', 'scratch', task)}): "
                        f"**{word}** its no-reuse run ({why}); to 90% (ours): {a9:,.0f} against {b9:,.0f}"
                        f"{missed('steps_to_90', 'reuse', task)}{missed('steps_to_90', 'scratch', task)}: "
                        f"{word9} ({why9})")
    with open(os.path.join(out, "reuse.md"), "w") as f:
        f.write("\n".join(md + [""] + verdicts) + "\n")
    fig, axes = plt.subplots(1, 2, figsize=(10.4, 4.6), sharey=True)
    top = 0
    for ax, level in zip(axes, ("steps_to_50", "steps_to_90")):
        for k, cond in enumerate(("scratch", "reuse")):
            xs, ys, lo, hi, hollow, zero = [], [], [], [], [], []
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
                zero.append(max(v) == 0)
                top = max(top, max(v))
            n = len({len(data.get((cond, t), [])) for t in tasks} - {0}) == 1 and len(data.get((cond, tasks[0]), []))
            ax.bar(xs, ys, width=0.34, color=COLORS[cond], alpha=0.9, yerr=[lo, hi], capsize=3,
                   label=f"{LABELS[cond]}" + (f", mean of {n} seeds" if n else ", mean over seeds"))
            for x, y, h, z, up in zip(xs, ys, hollow, zero, hi):
                if z:
                    # A bar of 0 (already at the level before its first new env step), not missing data.
                    ax.plot([x], [0], "D", color=COLORS[cond], mec="black", ms=6, clip_on=False, zorder=5)
                    ax.annotate("0", (x, 0), xytext=(0, 7), textcoords="offset points", ha="center",
                                va="bottom", fontsize=8, fontweight="bold")
                elif h:
                    ax.annotate("budget", (x, y + up), xytext=(0, 3), textcoords="offset points", ha="center",
                                va="bottom", fontsize=7)
        ax.set_xticks(range(len(tasks)))
        ax.set_xticklabels([SHORT.get(t[3:], t[3:]) for t in tasks])
        ax.set_xlabel("task, in the order learned")
        ax.set_title(f"env steps to {level[-2:]}% greedy success"
                     + (" (the paper's measure)" if level == "steps_to_50" else " (our target success)"), fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylim(0, top * 1.35 if top else 1)
    axes[0].set_ylabel("env steps (environment interactions)")
    axes[0].errorbar([], [], yerr=[], fmt="none", ecolor="black", capsize=3, label="error bar: min..max over seeds")
    axes[0].plot([], [], "D", color="white", mec="black", ms=6, ls="none",
                 label='0: at the level before its first new env step')
    if any(r[level] is None for rs in data.values() for r in rs for level in ("steps_to_50", "steps_to_90")):
        axes[0].plot([], [], " ", label='"budget": some seed never reached it (counted at its budget)')
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle("Reuse of past experience over a curriculum: env steps until each new task is learned, "
                 "with reuse (lifelong store) and from scratch\n" + SPELLED, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "reuse.png"), dpi=110)
    plt.close(fig)
    print("\n".join(md + [""] + verdicts))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/reuse")
