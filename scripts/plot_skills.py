#!/usr/bin/env python3
"""Tables of the skills and scheduler results (issue 16) from scripts/skills_results.sh's OUT dir.

Writes OUT/skills.md (per-skill success, the scheduler per command and mode with the reference,
failure kinds) and OUT/skills_curves.png (mean and min per-skill greedy success per seed).
A command's scheduler results are found by the command they record, not by their file names
(skills_results.sh names them by a slug, which changed once: scripts/lib.sh)."""
import glob
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402
from runs import slug  # noqa: E402


def load(path):
    with open(path) as f:
        return json.load(f)


def scheduled(run_dir):
    """{(command, mode): path} of the `lcagent run` results in RUN_DIR (<name>_open.json, <name>_closed.json)."""
    found = {}
    for mode in ("open", "closed"):
        for f in sorted(glob.glob(os.path.join(run_dir, f"*_{mode}.json"))):
            found[(load(f)["command"], mode)] = f
    return found


def main(out):
    lines = []
    seeds = sorted(glob.glob(os.path.join(out, "skills", "seed*.json")))
    if seeds:
        first = load(seeds[0])
        names = list(first["skills"].keys())
        lines.append("### Skills: greedy success per skill after training (30 starts each)\n")
        lines.append("| seed | env steps | wall-clock (s) | every skill >= 0.9 at (env steps, s) | " +
                     " | ".join(names) + " | mean | min |")
        lines.append("|" + "---|" * (len(names) + 6))
        for p in seeds:
            j = load(p)
            rows = runs.read_metrics(os.path.join(p[:-5], "metrics.csv"))
            first = next((r for r in rows if float(r["min_success"]) >= 0.9), None)
            at90 = f"{first['env_steps']}, {float(first['wall_s']):.0f}" if first else "never"
            cells = [f"{j['skills'][n]['success']:.2f}" for n in names]
            lines.append(f"| {j['seed']} | {j['env_steps']} | {j['wall_s']:.0f} | {at90} | " + " | ".join(cells) +
                         f" | {j['mean_success']:.2f} | {j['min_success']:.2f} |")
        lines.append("")
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for p in seeds:
            d = p[:-5]
            rows = runs.read_metrics(os.path.join(d, "metrics.csv"))
            x = [int(r["env_steps"]) for r in rows]
            seed = os.path.basename(d)
            line, = ax.plot(x, [float(r["mean_success"]) for r in rows], label=f"{seed} mean")
            ax.plot(x, [float(r["min_success"]) for r in rows], "--", color=line.get_color(), label=f"{seed} min")
        ax.set_xlabel("env steps")
        ax.set_ylabel("greedy success per skill")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "skills_curves.png"), dpi=120)
    run_dirs = sorted(glob.glob(os.path.join(out, "run", "seed*")))
    if run_dirs:
        lines.append("### The scheduler: success over 100 seeded starts (commands never trained as tasks)\n")
        header = "| command | " + " | ".join(f"{os.path.basename(r)} open | {os.path.basename(r)} closed" for r in run_dirs)
        lines.append(header + " | reference open | reference closed |")
        lines.append("|" + "---|" * (2 * len(run_dirs) + 3))
        results = {r: scheduled(r) for r in run_dirs}
        commands = []
        for f in sorted(glob.glob(os.path.join(run_dirs[0], "*_open.json"))):
            commands.append(load(f)["command"])
        failures = {}
        for c in commands:
            cells = []
            for r in run_dirs:
                for mode in ("open", "closed"):
                    f = results[r].get((c, mode))
                    if f:
                        j = load(f)
                        cells.append(f"{j['success']:.2f}")
                        for k, n in j["failures"].items():
                            failures.setdefault((c, mode), {}).setdefault(k, 0)
                            failures[(c, mode)][k] += n
                    else:
                        cells.append("-")
            ref = []
            task = slug(c)
            for mode in ("open", "closed"):
                matches = glob.glob(os.path.join(out, "reference", f"*_seed0.eval_{mode}.json"))
                val = "-"
                for m in matches:
                    j = load(m)
                    if slug(j["task"]) == task or _same_task(results, out, j["task"], c):
                        val = f"{j['success']:.2f}"
                ref.append(val)
            lines.append(f"| {c} | " + " | ".join(cells) + " | " + " | ".join(ref) + " |")
        lines.append("")
        kinds = sorted({k for v in failures.values() for k in v})
        lines.append("### Where the scheduler fails: failed episodes by first failure event, all seeds\n")
        lines.append("| command | mode | " + " | ".join(kinds) + " |")
        lines.append("|" + "---|" * (len(kinds) + 2))
        for (c, mode), v in sorted(failures.items()):
            lines.append(f"| {c} | {mode} | " + " | ".join(str(v.get(k, 0)) for k in kinds) + " |")
        lines.append("")
    with open(os.path.join(out, "skills.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


def _same_task(results, out, task, command):
    """A paraphrase's reference is the run of the task it means (the plan file records the task)."""
    f = results.get(os.path.join(out, "run", "seed0"), {}).get((command, "open"))
    return f is not None and load(f)["task"] == task


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/skills")
