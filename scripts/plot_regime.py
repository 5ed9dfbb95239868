#!/usr/bin/python3
"""Figures and tables of the paper's-regime experiment (issue 18) from scripts/regime_results.sh's runs.

usage: plot_regime.py OUT_DIR [POINTER_SUMMARY_CSV] [--head HEAD]
Reads OUT_DIR/HEAD/<task>/<rewards>_seed<S>/metrics.csv (the training runs of HEAD, default grid), OUT_DIR/round0/<head>/<task>/
seed<S>/metrics.csv (round 0: the untrained policy) and the pointer head's runs' summary
(default docs/agent_summary.csv, written by plot_agent_results.py from the pointer head's earlier runs). Writes
- OUT_DIR/HEAD/<task>.png, summary.{csv,md}, sparseness.png (plot_agent_results.py on the runs)
- OUT_DIR/HEAD/<task>_runs.png: per run, success and the env rewards seen against env steps (each line ends
  where its run stopped; dashed, and said in the title, only where some run is still in progress)
- OUT_DIR/regime.md: round-0 greedy success per head, the two heads side by side, the verdicts
- OUT_DIR/sparseness_heads.png: steps to 50% against random-policy sparseness, both heads, log-log
"""
import csv
import datetime
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_agent_results as par  # noqa: E402
import runs  # noqa: E402

plt = par.plt
TASKS = ["grasp_red", "stack_red_on_blue", "triple_stack"]
METHODS = ["vlm", "env", "oracle"]
MARKERS = {"pointer": "o", "grid": "s", "mixture": "D"}
HEAD = "grid"  # the head of the training runs (--head)


def read_summary(path):
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        for r in csv.DictReader(f):
            def num(k):
                return None if r[k] in ("", "None") else float(r[k])
            rows.append({"task": r["task"], "rewards": r["rewards"], "seed": r["seed"], "env_steps": int(r["env_steps"]),
                         "final_success": float(r["final_success"]), "steps_to_50": num("steps_to_50"),
                         "steps_to_90": num("steps_to_90"), "env_rewards": int(r["env_rewards"]),
                         "wall_s": float(r["wall_s"])})
    return rows


def cell(rs, key):
    """'mean (min..max)' over the runs, or 'not reached in k of n[; mean of the rest]'."""
    if not rs:
        return "-"
    v = [r[key] for r in rs if r[key] is not None]
    budget = max(r["env_steps"] for r in rs)
    if len(v) < len(rs):
        return f"not reached in {len(rs) - len(v)} of {len(rs)} (budget ~{budget:,})" + (f"; {sum(v) / len(v):,.0f}" if v else "")
    return f"{sum(v) / len(v):,.0f} ({min(v):,.0f}..{max(v):,.0f})"


def mean(rs, key):
    v = [r[key] for r in rs if r[key] is not None]
    return sum(v) / len(v) if v else None


def round0(out):
    """{(head, task): [success per seed]} from round 0 of the round0 runs."""
    res = {}
    for path in sorted(glob.glob(os.path.join(out, "round0", "*", "*", "seed*", "metrics.csv"))):
        head, task = path.split(os.sep)[-4], path.split(os.sep)[-3]
        rows = runs.read_metrics(path)
        if not rows:
            raise ValueError(f"{path}: no round yet")
        res.setdefault((head, task), []).append(float(rows[0]["eval_success"]))
    return res


def at_budget(rs):
    """Per seed, e.g. '0.18, 0.09 success after 100,898, 100,540 env steps with 671, 516 env rewards'."""
    return (", ".join(f"{r['final_success']:.2f}" for r in rs) + " success after "
            + ", ".join(f"{r['env_steps']:,}" for r in rs) + " env steps with "
            + ", ".join(f"{r['env_rewards']:,}" for r in rs) + " env rewards")


def run_dir(grid_dir, r):
    """The run directory of a summary row (regime_results.sh's layout)."""
    return runs.run_dir(os.path.join(grid_dir, r["task"]), r["rewards"], r["seed"])


def finished(rows, grid_dir):
    """Split summary rows into finished runs (regime_results.sh wrote <run>.json) and runs in progress."""
    done = lambda r: os.path.exists(run_dir(grid_dir, r) + ".json")  # noqa: E731
    return [r for r in rows if done(r)], [r for r in rows if not done(r)]


def verdicts(grid, grid_dir):
    lines = []
    by = lambda task, m: [r for r in grid if r["task"] == task and r["rewards"] == m]  # noqa: E731
    ours, base = by("stack_red_on_blue", "vlm"), by("stack_red_on_blue", "env")
    if ours and base:
        o = [r["steps_to_90"] for r in ours]
        b = [r["steps_to_90"] for r in base]
        o_ok = [x for x in o if x is not None]
        if len(o_ok) < len(o):
            v = "does not hold" if not o_ok else "partly"
            why = (f"ours reached 90% in {len(o_ok)} of {len(o)} seeds, the baseline in "
                   f"{sum(x is not None for x in b)} of {len(b)}; at the budget ours {at_budget(ours)}, the baseline "
                   f"{at_budget(base)}")
        elif all(x is None for x in b):
            v, why = "holds", f"ours reached 90% at {sum(o_ok) / len(o_ok):,.0f} steps (mean); the baseline never did within its budget"
        else:
            b_ok = [x for x in b if x is not None]
            ratio = (sum(b_ok) / len(b_ok)) / (sum(o_ok) / len(o_ok))
            missing = len(b) - len(b_ok)
            v = "holds" if ratio >= 3 or missing == len(b) else ("partly" if ratio > 1 else "does not hold")
            why = (f"ours {sum(o_ok) / len(o_ok):,.0f} against the baseline's {sum(b_ok) / len(b_ok):,.0f} steps to 90% "
                   f"(means; {ratio:.2f}x; baseline not reached in {missing} of {len(b)})")
        lines.append(f"- Stack red on blue, ours at 90% in at most a third of the baseline's steps: **{v}**: {why}.")
    ours, base = by("triple_stack", "vlm"), by("triple_stack", "env")
    if ours and base:
        # The paper's statement made countable: when ours reaches 50%, the baseline of the
        # same seed has seen at most 10 env rewards at that env-step count.
        reached = [r for r in ours if r["steps_to_50"] is not None]
        pairs = []
        for r in reached:
            b = next((x for x in base if x["seed"] == r["seed"]), None)
            if b is None:
                continue
            rows = par.read_run(os.path.join(run_dir(grid_dir, b), "metrics.csv"))
            at = next((x for x in rows if x["env_steps"] >= r["steps_to_50"]), rows[-1])
            pairs.append((r, b, at["env_rewards"]))
        few = [p for p in pairs if p[2] <= 10]
        v = ("holds" if len(reached) == len(ours) and pairs and len(few) == len(pairs) else
             "partly" if few else "does not hold")
        detail = "; ".join(
            f"seed {r['seed']}: ours at 50% after {r['steps_to_50']:,.0f} steps, the baseline then at {n} env rewards"
            + (f" (it reached 50% itself after {b['steps_to_50']:,.0f})" if b["steps_to_50"] is not None else "")
            for r, b, n in pairs)
        lines.append(f"- Triple Stack, ours reaches 50% while the baseline has seen at most 10 env rewards at that env-step "
                     f"count: **{v}**: ours reached 50% in {len(reached)} of {len(ours)} seeds"
                     + (f"; {detail}" if detail else "") + f"; at the budget ours {at_budget(ours)}, the baseline "
                     f"{at_budget(base)}.")
    return lines


def precision(rs):
    """Per run, the share of its sub-goal rewards the annotator agrees with; '-' where none were given."""
    v = [r.get("precision") for r in rs]
    return ", ".join(f"{x:.3f}" for x in v if x is not None) or "-"


def last10(rs):
    return ", ".join(f"{r['last10']:.2f}" for r in rs)


def curves(grid_dir, task, done):
    """OUT_DIR/HEAD/<task>_runs.png: per run, greedy success (a 5-evaluation moving mean) and the env rewards
    seen, against env steps; each run's line ends at its last row (where it stopped, at its target success
    or its budget, or where it is now); a run in progress is dashed, and the title says so only when one is
    drawn. The env-reward panel is what the paper's Triple Stack claim is about (the baseline "still has to
    receive a single reward"); it is on a log axis, where 0 has no place: while a run has seen no env reward
    its line runs along the panel's bottom edge, dotted, and a run that never saw one ends there in a
    triangle."""
    paths = runs.seed_runs(os.path.join(grid_dir, task))
    if not paths:
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.4))
    edge = a2.get_xaxis_transform()  # x in env steps, y in axes fractions: 0 is the bottom edge
    labelled = []
    any_running = any_none = False
    for rewards, seed, path in paths:
        rows = par.read_run(path)
        if len(rows) < 2:
            continue
        xs = [r["env_steps"] for r in rows]
        windows = [rows[max(0, i - 4):i + 1] for i in range(len(rows))]
        sm = [sum(r["eval_success"] for r in w) / len(w) for w in windows]
        running = (task, rewards, seed) not in done
        any_running |= running
        ls = "--" if running else "-"
        color = par.COLORS.get(rewards)
        label = None if rewards in labelled else par.LABELS.get(rewards, rewards)
        if label:
            labelled.append(rewards)
        a1.plot(xs, sm, ls, color=color, lw=1, label=label)
        env = [r["env_rewards"] for r in rows]
        first = next((i for i, v in enumerate(env) if v > 0), None)
        zeros = xs[:first + 1] if first is not None else xs  # up to the round that saw the first reward
        a2.plot(zeros, [0.012] * len(zeros), ":", color=color, lw=1.2, transform=edge, clip_on=False)
        if first is None:
            any_none = True
            a2.plot([xs[-1]], [0.012], "v", color=color, ms=7, transform=edge, clip_on=False)
        else:
            a2.plot(xs[first:], env[first:], ls, color=color, lw=1)
    a1.set_ylabel("greedy success rate, moving mean of 5 evaluations\n(fraction of 100 evaluation starts solved)")
    a1.set_title("greedy success of the policy", fontsize=9)
    a2.set_ylabel("env rewards seen so far (cumulative count, log scale)")
    a2.set_title("env rewards received in training (episodes that solved the task)", fontsize=9)
    a2.set_yscale("log")
    a2.set_ylim(bottom=0.4)
    a2.text(-0.012, 0.012, "0", transform=a2.transAxes, ha="right", va="center", fontsize=9)
    for rewards in labelled:
        a2.plot([], [], "-", color=par.COLORS.get(rewards), lw=1, label=par.LABELS.get(rewards, rewards))
    a2.plot([], [], ":", color="gray", lw=1.2, label="no env reward yet (0: drawn on the bottom edge)")
    if any_none:
        a2.plot([], [], "v", color="gray", ms=7, ls="none", label="run that never saw an env reward (its end)")
    for a in (a1, a2):
        a.set_xlabel("env steps (environment interactions)")
        a.grid(alpha=0.3, which="both")
        if any_running:
            a.plot([], [], "--", color="gray", lw=1, label="run still in progress")
        a.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{par.TITLES[task]}, {HEAD} policy head: one line per run (seed), ending where the run stopped"
                 + ("; dashed: still in progress" if any_running else ""), fontsize=10)
    fig.tight_layout(w_pad=3)
    fig.savefig(os.path.join(grid_dir, f"{task}_runs.png"), dpi=110)
    plt.close(fig)


def main(out, pointer_csv):
    grid_dir = os.path.join(out, HEAD)
    if os.path.isdir(grid_dir):
        par.main(grid_dir)
    grid, running = finished(read_summary(os.path.join(grid_dir, "summary.csv")), grid_dir)
    for r in grid:
        # Success on 100 evaluation starts moves by ~+-0.05 from round to round; the mean of the last
        # 10 evaluations says where a run ended more steadily than its final one.
        rows = par.read_run(os.path.join(run_dir(grid_dir, r), "metrics.csv"))
        r["last10"] = sum(x["eval_success"] for x in rows[-10:]) / len(rows[-10:])
        # Sub-goal reward precision over the whole run (the counters are cumulative); none for the env reward.
        given = rows[-1].get("subgoal_rewards", 0)
        r["precision"] = rows[-1].get("subgoal_rewards_true", 0) / given if given else None
    pointer = read_summary(pointer_csv)
    done = {(r["task"], r["rewards"], r["seed"]) for r in grid}
    for task in TASKS:
        curves(grid_dir, task, done)
    r0 = round0(out)
    md = [f"# The paper's regime, {HEAD} head: runs of scripts/regime_results.sh", "",
          f"Made by `scripts/plot_regime.py {out} --head {HEAD}` on {datetime.date.today().isoformat()} from the "
          f"runs in `{out}` (their commands: each run's config.json; the binary: `{out}/bin/COMMIT`).", ""]
    if r0:
        md += ["## Round 0: greedy success of the untrained policy", "",
               "| task | pointer head | grid head |", "|---|---|---|"]
        for task in TASKS:
            row = [par.TITLES[task]]
            for head in ("pointer", "grid"):
                v = r0.get((head, task), [])
                row.append(f"{sum(v) / len(v):.3f} ({', '.join(f'{x:.3f}' for x in v)}; {len(v)} seeds)" if v else "-")
            md.append("| " + " | ".join(row) + " |")
        md.append("")
    md += ["## Both heads side by side (steps to 50% / 90% greedy success; env rewards seen)", "",
           "| task | rewards | head | seeds | steps to 50% | steps to 90% | final success | last 10 evaluations | env rewards | "
           "sub-goal reward precision | wall s |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for task in TASKS:
        for m in METHODS:
            for head, rows in (("pointer", pointer), (HEAD, grid)):
                rs = [r for r in rows if r["task"] == task and r["rewards"] == m]
                if not rs:
                    continue
                md.append(f"| {par.TITLES[task]} | {m} | {head} | {len(rs)} | {cell(rs, 'steps_to_50')} | "
                          f"{cell(rs, 'steps_to_90')} | {mean(rs, 'final_success'):.2f} | "
                          f"{last10(rs) if head != 'pointer' else '-'} | "
                          f"{mean(rs, 'env_rewards'):,.0f} | "
                          f"{precision(rs)} | "
                          f"{mean(rs, 'wall_s'):,.0f} |")
    md += ["", "Pointer-head rows: the earlier runs of docs/agent_summary.csv, which stopped at their target "
           "success or a budget of ~5k-16k steps; last 10 evaluations: " + HEAD + "-head runs, per seed."]
    if running:
        md += ["", "Runs in progress (left out of the table and the verdicts; their curves are in the figures so far): "
               + "; ".join(f"{par.TITLES[r['task']]} {r['rewards']} seed {r['seed']} at {r['env_steps']:,} steps, "
                           f"success {r['final_success']:.2f}, {r['env_rewards']:,} env rewards" for r in running) + "."]
    md += ["", f"## Verdicts ({HEAD} head)", ""] + (verdicts(grid, grid_dir) or ["- no finished runs yet"])
    with open(os.path.join(out, "regime.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    # Sparseness figure with both heads: open markers where a seed did not reach 50% (plotted at its budget).
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    for head, rows in (("pointer", pointer), (HEAD, grid)):
        for m in ("vlm", "env"):
            pts = []
            for task, sp in par.SPARSENESS.items():
                rs = [r for r in rows if r["task"] == task and r["rewards"] == m]
                if not rs:
                    continue
                v = [r["steps_to_50"] if r["steps_to_50"] is not None else r["env_steps"] for r in rs]
                pts.append((sp, sum(v) / len(v), all(r["steps_to_50"] is not None for r in rs)))
            if not pts:
                continue
            ls = "-" if head != "pointer" else "--"
            ax.plot([p[0] for p in pts], [p[1] for p in pts], ls, color=par.COLORS[m], lw=1,
                    label=f"{par.LABELS[m]}, {head} head")
            for sp, y, reached in pts:
                # A lower bound where some seed ran out of budget; ours drawn larger, since on grasping the
                # two coincide (the plan's one sub-goal is the task).
                ax.plot([sp], [y], MARKERS[head] if reached else "^", color=par.COLORS[m],
                        mfc=par.COLORS[m] if reached else "white", ms=9 if m == "vlm" else 6)
    ax.plot([10, 1e6], [10, 1e6], "k:", lw=0.8, label="steps = sparseness")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.plot([], [], "o", color="gray", ls="none", label=f"filled: every seed reached 50% (pointer head: circle, {HEAD}: {'square' if HEAD == 'grid' else 'diamond'})")
    ax.plot([], [], "^", color="gray", mfc="white", ls="none", label="open triangle: some seed never reached 50%")
    ax.set_xlabel("task sparseness (env steps per success of a random policy)")
    ax.set_ylabel("env steps to 50% greedy success (mean over seeds)")
    ax.set_title("Env steps to learn a task (50% greedy success) against how sparse its reward is,\n"
                 "two policy heads (finished runs). A seed that never reached 50% counts at its\n"
                 "budget, so an open triangle is a lower bound; larger markers: ours", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sparseness_heads.png"), dpi=110)
    plt.close(fig)
    print("\n".join(md))


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--head" in args:
        i = args.index("--head")
        if i + 1 >= len(args) or args[i + 1] not in MARKERS or args[i + 1] == "pointer":
            sys.exit("plot_regime.py: --head takes grid or mixture (the head of the training runs)")
        HEAD = args[i + 1]
        del args[i:i + 2]
    main(args[0] if len(args) > 0 else "out/regime",
         args[1] if len(args) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs",
                                                             "agent_summary.csv"))
