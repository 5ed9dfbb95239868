#!/usr/bin/python3
"""The report pages of lcagent: DIR/report.md and DIR/report.html (one self-contained file: the
figures inline as PNG, a few episodes inline as MP4, the tables), for

- a reproduction (`lcagent reproduce --out DIR`, which runs this with --reproduce): each of the
  paper's claims beside what was measured, with a verdict by the paper's own measure;
- a run (`lcagent train`), a skills directory (`lcagent train-skills`) or a curriculum
  (`lcagent curriculum`): its curves, plan, per-round figures and episodes.

    usage: scripts/report.py DIR [--reproduce] [--quiet] [--docs DOCS_DIR] [--readme FILE]

--docs (a reproduction only) also writes DOCS_DIR/reproduction.md, the manual's results page: the
same page with its figures copied beside it (DOCS_DIR/reproduction_files/), its videos named.
--readme (a reproduction only) rewrites the region of FILE between the two lines
`<!-- verdicts: lcagent reproduce SCALE, begin ... -->` and `<!-- verdicts: lcagent reproduce SCALE, end -->`
with the verdict table, the command, the dates and the time per stage; its claims link to the
sections of DOCS_DIR/reproduction.md when --docs is given too.

`lcagent report DIR` runs it. The figures are PNGs in DIR/report_files/ (report.md links them).
Episode videos are made with the lcagent binary ($LCAGENT_BIN, set by `lcagent report`). The HTML
records, in <body data-check>, how many images and videos loaded and any script error, which
scripts/check_html.py reads in headless Chromium.
"""
import base64
import collections
import csv
import datetime
import html
import json
import math
import os
import shutil
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_run  # noqa: E402
import runs  # noqa: E402

COLORS = {"vlm": "tab:blue", "env": "tab:red", "oracle": "tab:green"}
LABELS = {"vlm": "ours (VLM sub-goal rewards)", "env": "baseline (env reward)", "oracle": "oracle (true captions)"}
TASKS = [("grasp_red", "Grasp the red object", 0.9), ("stack_red_on_blue", "Stack the red object on the blue object", 0.9),
         ("triple_stack", "Stack all three objects", 0.5)]
# The paper's curriculum (5.2): its task directories in a curriculum, and their names.
CURRICULUM = {"00_stack_red_on_blue": "T_RB: red on blue", "01_stack_blue_on_green": "T_BG: blue on green",
              "02_stack_green_on_red": "T_GR: green on red"}
# The paper's random-policy sparseness (its Figure 4), as an order of magnitude.
PAPER_SPARSENESS = {"grasp_red": "~10^1", "stack_red_on_blue": "~10^3", "triple_stack": "> 10^6"}


# ---------------------------------------------------------------------------------------------
# A small document: blocks rendered both as Markdown and as HTML.

VERDICT_COLUMNS = ["claim (paper section)", "the paper", "measured here", "verdict"]


def markdown_table(header, rows):
    """A Markdown table; a cell's "|" becomes "/" so it cannot split the row."""
    return ("| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n" +
            "\n".join("| " + " | ".join(c.replace("|", "/") for c in r) + " |" for r in rows))


class Doc:
    def __init__(self, out_dir):
        self.blocks = []
        self.files = os.path.join(out_dir, "report_files")
        self.out_dir = out_dir
        os.makedirs(self.files, exist_ok=True)

    def h(self, level, text, anchor=None):
        self.blocks.append(("h", level, text, anchor))

    def p(self, text):
        self.blocks.append(("p", text))

    def bullets(self, items):
        self.blocks.append(("ul", list(items)))

    def table(self, header, rows):
        self.blocks.append(("table", header, [[str(c) for c in r] for r in rows]))

    def figure(self, fig, name, caption):
        path = os.path.join(self.files, name + ".png")
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        self.image(path, caption)

    def image(self, path, caption):
        self.blocks.append(("img", path, caption))

    def video(self, path, caption):
        if os.path.isfile(path) and os.path.getsize(path) > 0:
            self.blocks.append(("video", path, caption))

    def markdown(self, docs_dir=None):
        """The page as Markdown, its figures linked relative to the report directory; with
        `docs_dir`, relative to DOCS_DIR, where the figures are copied (DOCS_DIR/reproduction_files/)
        and the videos, which stay in the report directory, are named but not linked."""
        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "ul":
                out.append("\n".join("- " + i for i in b[1]))
            elif b[0] == "table":
                out.append(markdown_table(b[1], b[2]))
            elif b[0] == "img" and docs_dir:
                name = os.path.relpath(b[1], self.out_dir).replace(os.sep, "_")
                os.makedirs(os.path.join(docs_dir, "reproduction_files"), exist_ok=True)
                shutil.copyfile(b[1], os.path.join(docs_dir, "reproduction_files", name))
                out.append(f"![{b[2]}](reproduction_files/{name})")
            elif b[0] == "img":
                out.append(f"![{b[2]}]({os.path.relpath(b[1], self.out_dir)})")
            elif b[0] == "video" and docs_dir:
                out.append(f"(Video in the report directory: {b[2]}, `{os.path.relpath(b[1], self.out_dir)}`.)")
            elif b[0] == "video":
                out.append(f"[video: {b[2]}]({os.path.relpath(b[1], self.out_dir)})")
        return "\n\n".join(out) + "\n"

    def html(self, title):
        def inline(text):  # **bold** and `code` of the Markdown, escaped
            parts, out, bold = html.escape(text).split("**"), [], False
            for i, part in enumerate(parts):
                if i:
                    out.append("<b>" if not bold else "</b>")
                    bold = not bold
                code = part.split("`")
                out.append("".join(f"<code>{c}</code>" if k % 2 else c for k, c in enumerate(code)))
            if bold:
                out.append("</b>")
            return "".join(out)

        body = []
        for b in self.blocks:
            if b[0] == "h":
                anchor = f' id="{b[3]}"' if b[3] else ""
                body.append(f"<h{b[1]}{anchor}>{inline(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                body.append(f"<p>{inline(b[1])}</p>")
            elif b[0] == "ul":
                body.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in b[1]) + "</ul>")
            elif b[0] == "table":
                head = "".join(f"<th>{inline(c)}</th>" for c in b[1])
                rows = "".join("<tr>" + "".join(f"<td class=\"{verdict_class(c)}\">{inline(c)}</td>" for c in r) + "</tr>"
                               for r in b[2])
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
            elif b[0] == "img":
                with open(b[1], "rb") as f:
                    data = base64.b64encode(f.read()).decode()
                body.append(f'<figure><img alt="{html.escape(b[2])}" src="data:image/png;base64,{data}">'
                            f"<figcaption>{inline(b[2])}</figcaption></figure>")
            elif b[0] == "video":
                with open(b[1], "rb") as f:
                    data = base64.b64encode(f.read()).decode()
                body.append(f'<figure><video controls muted loop preload="auto" src="data:video/mp4;base64,{data}">'
                            f"</video><figcaption>{inline(b[2])}</figcaption></figure>")
        return HTML_PAGE.format(title=html.escape(title), body="\n".join(body))


def verdict_class(cell):
    c = cell.strip("*").lower()
    if c.startswith("holds"):
        return "holds"
    if c.startswith("partly"):
        return "partly"
    if c.startswith("does not hold"):
        return "fails"
    return ""


# The page checks itself: every image decoded, every video able to play, no script error; the
# result goes into <body data-check> for scripts/check_html.py (headless Chromium) to read.
HTML_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<script>
window.lcagentErrors = [];
window.addEventListener("error", e => lcagentErrors.push(String(e.message || (e.target && e.target.tagName))), true);
const lcagentConsoleError = console.error;
console.error = (...a) => {{ lcagentErrors.push(a.join(" ")); lcagentConsoleError.apply(console, a); }};
function lcagentCheck() {{
  const im = [...document.images], vs = [...document.querySelectorAll("video")];
  document.body.setAttribute("data-check", JSON.stringify({{
    images: im.length, images_loaded: im.filter(i => i.complete && i.naturalWidth > 0).length,
    videos: vs.length, videos_loaded: vs.filter(v => v.readyState >= 2 && v.videoWidth > 0).length,
    errors: lcagentErrors}}));
}}
window.addEventListener("load", () => setTimeout(lcagentCheck, 500));
</script>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }}
th, td {{ border: 1px solid #ccc; padding: 4px 8px; text-align: left; vertical-align: top; }}
th {{ background: #f3f3f3; }}
td.holds {{ background: #e3f6e3; }} td.partly {{ background: #fff4d6; }} td.fails {{ background: #fbe1e1; }}
figure {{ margin: 1em 0; }} img, video {{ max-width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.9em; color: #555; }} code {{ background: #f5f5f5; padding: 0 3px; }}
</style></head>
<body>
{body}
</body></html>
"""


# ---------------------------------------------------------------------------------------------
# Reading runs.

def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def metrics(run):
    try:
        return runs.read_metrics(os.path.join(run, "metrics.csv"))
    except (OSError, ValueError):
        return []


def evaluated(rows, key="eval_success"):
    return [r for r in rows if isinstance(r.get(key), (int, float)) and not math.isnan(r[key])]


def value_at(rows, steps, key):
    v = rows[0][key] if rows else None
    for r in rows:
        if r["env_steps"] <= steps:
            v = r[key]
    return v


def fmt_steps(v):
    return "-" if v is None else f"{v:,}"


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def end_steps(by):
    """The env steps of the longest of ours' (by["vlm"]) and the baseline's (by["env"]) runs: the budget."""
    return max((r[-1]["env_steps"] for r in by["vlm"] + by["env"] if r), default=0)


def end_figures(by):
    """What ours (by["vlm"]) and the baseline (by["env"]) reached by the end of their runs, seed by
    seed (metrics rows of each): the figures to compare where neither reached the level."""
    def column(rewards, key, form):
        return ", ".join(form(r[-1][key]) for r in by[rewards] if r)
    budget = end_steps(by)
    return (f"at the end of the runs (up to {budget:,} env steps) final success ours "
            f"{column('vlm', 'eval_success', '{:.2f}'.format)}, baseline {column('env', 'eval_success', '{:.2f}'.format)}; "
            f"env rewards seen ours {column('vlm', 'env_rewards', '{:,}'.format)}, baseline "
            f"{column('env', 'env_rewards', '{:,}'.format)}")


def summary(values, budget=None):
    """'1,146 (985..1,914)' over the seeds; runs that never got there count as not reached."""
    got = [v for v in values if v is not None]
    missed = len(values) - len(got)
    if not got:
        return f"not reached in {len(values)}" + (f" (budget {budget:,})" if budget else "")
    text = f"{round(mean(got)):,}" + (f" ({min(got):,}..{max(got):,})" if len(got) > 1 else "")
    return text + (f"; not reached in {missed} of {len(values)}" if missed else "")


def oracle_ablation(head, text, level, ours, by):
    """The oracle's line of "what the paper did not measure": true captions against the VLM's."""
    oracle = [runs.steps_to(r, level) for r in by["oracle"]]
    got_o, got = [x for x in oracle if x is not None], [x for x in ours if x is not None]
    start = f"Oracle ablation ({head} head, {text}): "
    if not got_o and not got:
        final = mean([r[-1]["eval_success"] for r in by["oracle"] if evaluated(r)])
        mine = mean([r[-1]["eval_success"] for r in by["vlm"] if evaluated(r)])
        return (start + f"neither true captions nor ours reach {level:.0%} within the budget (final greedy success "
                f"{final:.2f} against {mine:.2f}): the head, not the VLM, is the limit.")
    cost = "little" if got_o and got and mean(got) <= 1.3 * mean(got_o) else "steps"
    return (start + f"true captions reach {level:.0%} at {summary(oracle)} env steps, ours at {summary(ours)}: "
            f"the VLM's errors cost {cost}.")


def fig_curves(groups, title, level=None, labels=LABELS):
    """One panel per (task title, {rewards: [rows per seed]}) in `groups`; `labels` names each key."""
    fig, axes = plt.subplots(1, len(groups), figsize=(5.2 * len(groups), 3.8), squeeze=False)
    for ax, (name, by_rewards) in zip(axes[0], groups):
        for rewards, seeds in by_rewards.items():
            for k, rows in enumerate(seeds):
                e = evaluated(rows)
                ax.plot([r["env_steps"] for r in e], [r["eval_success"] for r in e], color=COLORS.get(rewards, "gray"),
                        alpha=0.85, lw=1.4, label=labels.get(rewards, rewards) if k == 0 else None)
        if level:
            ax.axhline(level, color="gray", ls=":", lw=1)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("training env steps")
        ax.set_ylabel("greedy success")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------------------------
# The reproduction: one section per stage, each returning its rows of the verdict table.

class Reproduction:
    def __init__(self, out):
        self.out = out
        self.plan = load_json(os.path.join(out, "reproduction.json")) or {"stages": []}
        self.stages = {s["name"]: s for s in self.plan["stages"]}
        self.verdicts = []  # (claim, paper, measured, verdict)
        self.extras = []    # what the paper did not measure
        self.sections = []  # the section heading of each verdict
        self.section = None
        self._jobs_rows = None

    def path(self, *parts):
        return os.path.join(self.out, *parts)

    def job_ids(self, stage):
        return [j["id"] for j in self.stages.get(stage, {}).get("jobs", [])]

    def done(self, job_id):
        return os.path.isfile(self.path(job_id + ".json"))

    def heading(self, doc, text, anchor):
        """A stage's section; the verdicts given after it link to it from the README."""
        self.section = text
        doc.h(2, text, anchor)

    def verdict(self, claim, paper, measured, verdict):
        self.verdicts.append((claim, paper, measured, verdict))
        self.sections.append(self.section)

    # -- sparseness
    def sparseness(self, doc):
        rows, found = [], {}
        for job in self.job_ids("sparseness"):
            j = load_json(self.path(job + ".json"))
            if not j:
                continue
            slug = os.path.basename(job)
            found[slug] = j
            v = j.get("steps_per_success")
            bound = j.get("lower_bound_only")
            rows.append([j.get("task", slug), f"{v:,.0f}" if v else "-",
                         f"{j.get('ci95_low', 0):,.0f} .. {j.get('ci95_high', 0):,.0f}" if v else "-",
                         f"10^{math.log10(v):.1f}" + (" (lower bound)" if bound else "") if v else "-",
                         PAPER_SPARSENESS.get(slug, "?")] + (
                            # Splitting: P(level 1) from whole episodes, then P(success | level 1) from
                            # continuations of the level-1 states; the successes are the continuations'.
                            [f"{j.get('continuation_successes', '-')} of {j.get('continuations', 0):,} continuations",
                             f"{j.get('total_steps', 0):,} (split at \"{j.get('level1', '?')}\")"]
                            if j.get("method") == "split" else
                            [f"{j.get('successes', '-')}", f"{j.get('steps', 0):,}"]))
        if not rows:
            return found
        self.heading(doc, "Sparseness of the tasks (5.1)", "sparseness")
        doc.p("Env steps a uniform random policy needs per success (`lcagent sparseness`), 95% intervals: exact Poisson for a count of successes, the delta method for a split estimate (Triple Stack: whole episodes to the split level, then continuations from it).")
        doc.table(["task", "steps per success", "95% interval", "order", "paper", "successes", "env steps"], rows)
        orders_ok = all(abs(math.log10(found[s]["steps_per_success"]) - e) < 1 for s, e in
                        (("grasp_red", 1), ("stack_red_on_blue", 3)) if s in found and found[s].get("steps_per_success"))
        measured = "; ".join(f"{r[0]}: {r[3]}" for r in rows)
        verdict = ("holds" if orders_ok else "does not hold") + (
            "" if "triple_stack" in found else " for grasp and stack (Triple Stack's estimate is in --full)")
        if "triple_stack" in found and found["triple_stack"].get("steps_per_success", 0) < 1e6:
            verdict = "partly: grasp and stack as the paper; Triple Stack sparse but under the paper's 10^6"
        self.verdict("Sparseness: 10^1 (grasp), 10^3 (stack), 10^6 (Triple Stack) random steps per success (5.1)",
                     "~10^1, ~10^3, > 10^6", measured, verdict)
        return found

    # -- exploration
    def explore(self, doc, head, sparseness):
        stage = "explore-" + head
        ids = self.job_ids(stage)
        if not ids:
            return None
        self.heading(doc, f"Exploration, {head} head (5.1)", stage)
        head_note = {"pointer": "the object-centric default head: it points at objects, so it explores well by itself",
                     "grid": "the prior-free grid head, the paper's regime",
                     "mixture": "the mixture head with BC on the scene's symmetries (no object prior)"}[head]
        doc.p(f"Ours (VLM sub-goal rewards plus the env reward) against the baseline (env reward only), {head_note}. "
              "Steps are training env steps to the greedy success level; a run stops at its target.")
        table, groups, results = [], [], {}
        for slug, text, target in TASKS:
            by = {}
            for rewards in ("vlm", "env", "oracle"):
                for job in ids:
                    if f"/{slug}/{rewards}_seed" in job and self.done(job):
                        by.setdefault(rewards, []).append(metrics(self.path(job)))
            if not by:
                continue
            groups.append((text, by))
            results[slug] = by
            for rewards, seeds in by.items():
                table.append([text, LABELS[rewards], len(seeds), summary([runs.steps_to(r, 0.5) for r in seeds]),
                              summary([runs.steps_to(r, 0.9) for r in seeds]),
                              f"{mean([r[-1]['eval_success'] for r in seeds if evaluated(r)]):.2f}" if seeds else "-",
                              f"{mean([r[-1]['env_rewards'] for r in seeds if r]):,.0f}"])
        if not groups:
            doc.p("No run of this stage has finished yet.")
            return None
        every = {}  # --eval-every K of the runs: "steps to a level" has the resolution of K rounds
        for job in ids:
            config = load_json(self.path(job, "config.json")) if self.done(job) else None
            if config and config.get("eval_every", 1) > 1:
                every.setdefault(config["eval_every"], []).append(next(t for s, t, _ in TASKS if f"/{s}/" in job))
        if every:
            doc.p("Evaluated after every " + "; ".join(
                f"{ {2: '2nd', 3: '3rd'}.get(k, f'{k}th')} round on {', '.join(sorted(set(tasks), key=[t for _, t, _ in TASKS].index))}"
                for k, tasks in sorted(every.items())) + " (and after the first and the last), so a step count to "
                "a level has the resolution of that many rounds; evaluation does not change what is learned.")
        doc.table(["task", "rewards", "seeds", "steps to 50%", "steps to 90%", "final success", "env rewards seen (mean)"],
                  table)
        doc.figure(fig_curves(groups, f"{head} head: greedy success against env steps"), f"explore_{head}",
                   f"Learning curves, {head} head (one line per seed).")
        for slug, text, _ in TASKS:  # what ours learned: two greedy episodes of its first seed's policy
            run = next((self.path(j) for j in ids if f"/{slug}/vlm_seed" in j and self.done(j)), None)
            # a run kept without its checkpoints (scripts/keep_results.py) has no policy to film
            if run and os.path.isfile(os.path.join(run, "checkpoints", "LATEST")):
                folder = os.path.join(doc.files, f"explore_{head}_{slug}")
                if eval_video(run, folder, 2):
                    doc.video(os.path.join(folder, "episode_00", "episode.mp4"),
                              f"{text}, {head} head: a greedy episode of ours' trained policy (`lcagent eval --video`)")
        for slug, text, target in TASKS:
            by = results.get(slug)
            if not by or "vlm" not in by or "env" not in by:
                continue
            level = 0.5 if slug == "triple_stack" else 0.9
            ours = [runs.steps_to(r, level) for r in by["vlm"]]
            base = [runs.steps_to(r, level) for r in by["env"]]
            budget = end_steps(by)
            mo = mean([x if x is not None else budget for x in ours])
            mb = mean([x if x is not None else budget for x in base])
            ratio = mb / mo if mo else None
            both_missed = all(x is None for x in ours + base)
            env_at = []
            for ro, rb in zip(by["vlm"], by["env"]):
                s = runs.steps_to(ro, level)
                if s is not None and rb:
                    env_at.append(value_at(rb, s, "env_rewards"))
            seeds = len(by["vlm"])
            measured = (f"{seeds} seed{'s' if seeds > 1 else ''}: steps to {level:.0%}: ours {summary(ours)}, "
                        f"baseline {summary(base)}"
                        + (f"; ratio {ratio:.2f}x on the means" if ratio and not both_missed else "")
                        + (f"; the baseline's env rewards when ours got there: {', '.join(map(str, env_at))}"
                           if slug == "triple_stack" and env_at else ""))
            if both_missed:  # then what each method reached by the end is the figure to compare
                measured += "; " + end_figures(by)
            if slug == "grasp_red":
                verdict = "n/a: the one sub-goal is the task, so ours is the baseline"
            elif both_missed:
                verdict = "does not hold: neither reaches the level within the budget"
            elif slug == "triple_stack":
                never = env_at and all(e == 0 for e in env_at)
                verdict = ("holds" if never and all(x is not None for x in ours) else
                           "partly: ours is faster, but the baseline is rewarded too" if ratio and ratio > 1.1 else
                           "does not hold")
            else:
                verdict = ("holds" if ratio and ratio >= 2 else "partly: ours is faster, by less than 2x" if ratio and
                           ratio > 1.1 else "does not hold: ours is no faster")
            paper = ("ours learns Triple Stack; the baseline never receives a reward in 10^6 steps" if slug ==
                     "triple_stack" else "ours learns several times faster than the baseline")
            if seeds < 3 and not verdict.startswith("n/a"):
                verdict += f" (on {seeds} seed{'s' if seeds > 1 else ''}; --full runs 3)"
            self.verdict(f"Exploration, {text}, {head} head (5.1)", paper, measured, verdict)
            if "oracle" in by:
                self.extras.append(oracle_ablation(head, text, level, ours, by))
        return results

    def heads(self, explored):
        """Head ablation: ours' and the baseline's steps to each task's level, head by head."""
        for slug, text, _ in TASKS:
            level = 0.5 if slug == "triple_stack" else 0.9
            cells = []
            for head, results in explored.items():
                by = (results or {}).get(slug)
                if not by or "vlm" not in by or "env" not in by:
                    continue
                cells.append(f"{head} {summary([runs.steps_to(r, level) for r in by['vlm']])} / "
                             f"{summary([runs.steps_to(r, level) for r in by['env']])}")
            if len(cells) > 1:
                self.extras.append(f"Head ablation ({text}): steps to {level:.0%}, ours / baseline: " + "; ".join(cells) +
                                   ".")

    def relation(self, doc, sparseness, explored):
        rows, holds = [], []
        for head, results in explored.items():
            if not results:
                continue
            pts = []
            for slug, text, _ in TASKS:
                if slug in results and slug in sparseness and "vlm" in results[slug]:
                    s = steps_to_mean = mean([runs.steps_to(r, 0.5) for r in results[slug]["vlm"]])
                    if s and sparseness[slug].get("steps_per_success"):
                        pts.append((slug, sparseness[slug]["steps_per_success"], steps_to_mean))
            if len(pts) < 2:
                continue
            (a, sa, la), (b, sb, lb) = pts[0], pts[-1]
            grow_sparse, grow_learn = sb / sa, lb / la
            holds.append(grow_learn < grow_sparse)
            rows.append([head, f"{a} -> {b}", f"{grow_sparse:,.0f}x", f"{grow_learn:,.1f}x"])
        if not rows:
            return
        self.heading(doc, "Steps to learn against sparseness (5.1)", "relation")
        doc.table(["head", "tasks", "sparseness grows", "ours' steps to 50% grow"], rows)
        self.verdict("Steps to a success rate grow more slowly than sparseness (5.1)", "sub-linear growth",
                     "; ".join(f"{r[0]}: sparseness x{r[2][:-1]}, steps x{r[3][:-1]}" for r in rows),
                     "holds" if all(holds) else "partly" if any(holds) else "does not hold")

    # -- reuse
    def reuse(self, doc):
        ids = self.job_ids("reuse")
        if not ids:
            return
        self.heading(doc, "Reuse of the lifelong buffer (5.2)", "reuse")
        doc.p("Three tasks learned in sequence over one lifelong store (T_RB, T_BG, T_GR); with reuse each task "
              "first extracts what the earlier ones stored, from scratch it does not. The paper's measure: "
              "steps to 50% success.")
        heads = sorted({j.split("/")[1] for j in ids})
        for head in heads:
            per = {"reuse": {}, "scratch": {}}
            for job in ids:
                if f"reuse/{head}/" not in job or not self.done(job):
                    continue
                cond = os.path.basename(job)
                for t in sorted(os.listdir(self.path(job))):
                    if os.path.isfile(self.path(job, t, "metrics.csv")):
                        per[cond].setdefault(t, []).append(metrics(self.path(job, t)))
            tasks = sorted(set(per["reuse"]) | set(per["scratch"]))
            if not tasks:
                continue
            table, better = [], []
            for i, t in enumerate(tasks):
                r50 = [runs.steps_to(r, 0.5) for r in per["reuse"].get(t, [])]
                s50 = [runs.steps_to(r, 0.5) for r in per["scratch"].get(t, [])]
                r90 = [runs.steps_to(r, 0.9) for r in per["reuse"].get(t, [])]
                s90 = [runs.steps_to(r, 0.9) for r in per["scratch"].get(t, [])]
                start = mean([evaluated(r)[0]["eval_success"] for r in per["reuse"].get(t, []) if evaluated(r)])
                table.append([CURRICULUM.get(t, t), summary(r50), summary(s50), summary(r90), summary(s90),
                              f"{start:.2f}" if start is not None else "-"])
                if i > 0 and r50 and s50:
                    better.append((mean([x if x is not None else 10**9 for x in r50]) <
                                   mean([x if x is not None else 10**9 for x in s50])))
            doc.h(3, f"{head} head")
            doc.table(["task", "to 50% with reuse", "to 50% from scratch", "to 90% with reuse", "to 90% from scratch",
                       "success at round 0 with reuse"], table)
            groups = [(CURRICULUM.get(t, t), {"vlm": per["reuse"].get(t, []), "env": per["scratch"].get(t, [])})
                      for t in tasks]
            fig = fig_curves(groups, f"reuse ({head} head): blue with reuse, red from scratch",
                             labels={"vlm": "with reuse", "env": "from scratch"})
            doc.figure(fig, f"reuse_{head}", f"Each task's curves with reuse (blue) and from scratch (red), {head} head. "
                       "T_RB, the first task, has nothing to reuse: its two curves are one run.")
            verdict = ("holds" if better and all(better) else "partly: faster for some tasks" if any(better) else
                       "does not hold")
            seeds = max(len(per["reuse"].get(t, [])) for t in tasks)
            if seeds < 3:
                verdict += f" (on {seeds} seed{'s' if seeds > 1 else ''}; --full runs 3)"
            self.verdict(f"Reuse: tasks 2 and 3 learned faster from the lifelong store, {head} head (5.2)",
                         "fewer steps to 50% with reuse", "; ".join(f"{r[0]}: {r[1]} with, {r[2]} without" for r in table[1:]),
                         verdict)

    # -- skills
    def skills(self, doc):
        ids = [j for j in self.job_ids("skills") if "/train/" not in j]
        results = [(j, load_json(self.path(j + ".json"))) for j in ids if self.done(j)]
        trained = [(j, load_json(self.path(j + ".json")) or {}) for j in self.job_ids("skills")
                   if "/train/" in j and self.done(j)]
        if not results and not trained:
            return
        self.heading(doc, "Scheduling learned skills for new commands (5.3)", "skills")
        if trained:
            doc.p("The skills (`lcagent train-skills`: one policy for every grasp and every two-object stack, each "
                  "rewarded by the VLM), their greedy success when training stopped:")
            doc.table(["skills", "env steps", "skills in it", "mean success", "lowest (skill)"],
                      [[os.path.basename(j), f"{t.get('env_steps', 0):,}", len(t.get("skills", {})),
                        f"{t.get('mean_success', 0):.2f}",
                        f"{t.get('min_success', 0):.2f} (" + ", ".join(
                            k for k, v in t.get("skills", {}).items() if v.get("success") == t.get("min_success")) + ")"]
                       for j, t in trained])
        plan_args = {j["id"]: j["args"] for j in self.stages["skills"]["jobs"]}
        # One row per command and loop, over the skills of every seed: the full scale schedules 11
        # commands both ways with 3 seeds' skills, 66 runs a table of that many rows would list.
        groups, successes, closed = {}, [], {}
        for job, r in results:
            args = plan_args.get(job, [])
            command = args[1] if len(args) > 1 else job
            loop = "closed" if "--recover" in args else "open"
            skills = "shipped" if "--skills" not in args else args[args.index("--skills") + 1].split("/")[-1]
            s = r.get("success")
            successes.append(s)
            closed.setdefault(loop, []).append(s)
            g = groups.setdefault((command, loop), {"skills": [], "success": [], "episodes": 0, "failures": {}})
            g["skills"].append(skills)
            g["success"].append(s)
            g["episodes"] += r.get("episodes", 0) or 0
            for k, v in (r.get("failures") or {}).items():
                g["failures"][k] = g["failures"].get(k, 0) + v
            self_video = self.path(job, "episodes.mp4")
            if os.path.isfile(self_video):
                doc.video(self_video, f"`lcagent run \"{command}\"` ({loop}-loop), the first episodes")

        def spread(xs):
            xs = [x for x in xs if x is not None]
            if not xs:
                return "-"
            return f"{mean(xs):.2f}" + (f" ({min(xs):.2f}..{max(xs):.2f})" if len(xs) > 1 else "")
        rows = [[command, loop, ", ".join(g["skills"]), g["episodes"], spread(g["success"]),
                 ", ".join(f"{k} {v}" for k, v in g["failures"].items()) or "-"]
                for (command, loop), g in groups.items()]
        if not results:
            return
        doc.table(["command", "loop", "skills", "episodes", "success (min..max over the skills)", "failures"], rows)
        lo = min(s for s in successes if s is not None)
        starts = sum(r.get("episodes", 0) for _, r in results)
        hi = max(s for s in successes if s is not None)
        span = f"{lo:.2f}" + (f"..{hi:.2f}" if hi > lo else "")
        runs_text = f"{len(successes)} command run{'s' if len(successes) > 1 else ''}"
        self.verdict("Learned skills scheduled for commands never trained as tasks (5.3)",
                     "the scheduled skills carry out new commands", f"success {span} over {runs_text}, {starts:,} starts",
                     "holds" if lo >= 0.9 else "partly" if lo >= 0.5 else "does not hold")
        if "open" in closed and "closed" in closed:
            self.extras.append(f"Closed-loop scheduling (re-entering the plan where the VLM misses an effect): mean "
                               f"success {mean(closed['closed']):.2f} against {mean(closed['open']):.2f} open-loop.")

    # -- imitation
    def imitation(self, doc):
        ids = self.job_ids("imitation")
        reads = [j for j in ids if "/read/" in j and self.done(j)]
        if not reads:
            return
        self.heading(doc, "Imitating a video demonstration (5.4)", "imitation")
        doc.p("A scripted expert's video (`lcagent demo-video`) is read into sub-goals by the VLM and reproduced by the "
              "skills from a new start (`lcagent imitate`). The hand and the gripper are never in the VLM's training data.")
        by = {}
        for j in reads:
            emb = j.split("/read/")[1].split("/")[0]
            by.setdefault(emb, []).append((j, load_json(self.path(j + ".json")) or {}))
        rows = []
        for emb, items in by.items():
            # Read exactly: the sequence is the expert's plan; reproduced: the reproduction's final
            # "on top" relations are the demonstration's.
            n = len(items)
            read = reproduced = refused = solved = 0
            for j, r in items:
                demo = load_json(self.path(j.replace("/read/", "/demos/") + ".json")) or {}
                solved += bool(demo.get("solved"))
                if "error" in r or not r.get("reproductions"):
                    refused += "error" in r
                    continue
                read += r.get("sequence") == demo.get("plan")
                reproduced += sorted(r["reproductions"][0].get("final_on_top", [])) == sorted(demo.get("final_on_top", []))
            rows.append([emb, n, f"{solved}/{n}", f"{read}/{n} ({read / n:.2f})", f"{reproduced}/{n} ({reproduced / n:.2f})",
                         refused])
            for j, r in items[:1]:
                strip = self.path(j, "strip.png")
                if os.path.isfile(strip):
                    doc.image(strip, f"{emb}: the demonstration's key frames (top) and the reproduction (bottom)")
                doc.video(self.path(j, "imitation.mp4"), f"{emb}: the demonstration above its reproduction")
            if emb in ("hand", "gripper"):
                self.extras.append(f"Held-out embodiment ({emb}, never in the VLM's training data): sequence read exactly "
                                   f"in {read} of {n}, reproduced in {reproduced} of {n}.")
        doc.table(["who demonstrates", "demonstrations", "solved by the expert", "sub-goal sequence read exactly",
                   "reproduced", "refused readings"], rows)
        hand = next((r for r in rows if r[0] == "hand"), None)
        if hand:
            n = hand[1]
            frac = int(hand[4].split("/")[0]) / n
            verdict = ("holds" if frac >= 0.9 else
                       f"partly: {frac:.2f} of the hand's demonstrations reproduced, under 0.9" if frac >= 0.5
                       else f"does not hold: reproduced in {frac:.2f}")
            if n < 10:
                verdict += f" (on {n} demonstration{'s' if n > 1 else ''}: not a rate; --full reads 50)"
            self.verdict("Imitation of a video of a hand (5.4)", "the demonstrated task is reproduced",
                         f"hand: read {hand[3]}, reproduced {hand[4]}", verdict)

    # -- the VLM study
    def vlm_study(self, doc):
        study = self.path("vlm-study", "study", "study.csv")
        if not os.path.isfile(study):
            return
        with open(study) as f:
            rows = sorted(csv.DictReader(f), key=lambda r: int(r["size"]))
        if not rows:
            return
        self.heading(doc, "The VLM's precision and recall against training pairs (appendix)", "vlm-study")
        # train_seconds, not wall_seconds: a size resumed after a kill has the wall time of its last part only.
        doc.table(["pairs", "epochs", "precision", "recall", "training seconds"],
                  [[r["size"], r["epochs"], r["precision"], r["recall"], r.get("train_seconds") or r.get("seconds", "-")]
                   for r in rows])
        png = os.path.join(doc.files, "vlm_study.png")
        subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "plot_vlm_study.py"),
                        study, png], check=True, stdout=subprocess.DEVNULL)
        doc.image(png, "Held-out precision and recall against training pairs (`scripts/plot_vlm_study.py`).")
        k = next((r for r in rows if int(r["size"]) == 1000), None)
        grows = all(float(b["precision"]) >= float(a["precision"]) - 0.01 for a, b in zip(rows, rows[1:]))
        enough = k and float(k["precision"]) >= 0.95 and float(k["recall"]) >= 0.95
        self.verdict("The VLM: precision and recall grow with data, ~10^3 pairs enough (appendix)",
                     "~10^3 pairs give high precision and recall (fine-tuned from pretrained CLIP)",
                     f"1,000 pairs: precision {k['precision']}, recall {k['recall']}" if k else "no 1,000-pair point",
                     "holds" if grows and enough else "partly: it grows, but 10^3 pairs from scratch are not enough"
                     if grows else "does not hold")

    def jobs_rows(self):
        """jobs.csv's rows, a job's last line only (a job failed, then ran, counts as ran); read once,
        the page's header, its time table and the README's all use them."""
        if self._jobs_rows is None:
            path = self.path("jobs.csv")
            last = {}
            if os.path.isfile(path):
                with open(path) as f:
                    last = {r["id"]: r for r in csv.DictReader(f)}
            self._jobs_rows = list(last.values())
        return self._jobs_rows

    def progress(self):
        """A line saying which stages are still running, or None when every planned job is done: a
        page written part way through a reproduction says so instead of passing for the whole."""
        pending, total, done = [], 0, 0
        for stage in self.plan["stages"]:
            ids = self.job_ids(stage["name"])
            n = sum(self.done(j) for j in ids)
            total, done = total + len(ids), done + n
            if n < len(ids):
                pending.append(f"`{stage['name']}` ({n} of {len(ids)} job{'s' if len(ids) != 1 else ''})")
        if not pending:
            return None
        return (f"**In progress**: {done} of {total} jobs done. Not finished: {', '.join(pending)}; "
                "their sections and verdicts rest on the runs done so far. The same `lcagent reproduce` "
                "command continues it.")

    def timings(self):
        per = {}
        for r in self.jobs_rows():
            d = per.setdefault(r["stage"], {"ran": 0, "adopted": 0, "failed": 0, "seconds": 0.0})
            state = r["state"] if r["state"] in d else "ran"
            d[state] += 1
            d["seconds"] += float(r["wall_s"] or 0)
        order = [st["name"] for st in self.plan["stages"]]  # the plan's order, then any other stage run here
        return dict(sorted(per.items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else len(order)))


def readme_markers(scale):
    return (f"<!-- verdicts: lcagent reproduce {scale}, begin (lcagent report --readme writes these lines) -->",
            f"<!-- verdicts: lcagent reproduce {scale}, end -->")


def stage_times(per):
    """'sparseness 10 min, vlm-study 1.3 h, ...': the seconds of each stage's jobs, summed."""
    def text(sec):
        return f"{sec / 3600:.1f} h" if sec >= 5400 else f"{sec / 60:.0f} min" if sec >= 90 else f"{sec:.0f} s"
    return ", ".join(f"{s} {text(d['seconds'])}" + (f" ({d['adopted']} runs adopted)" if d["adopted"] else "")
                     for s, d in per.items())


def write_readme_region(readme, rep, command, dates, progress, docs_dir, cores, parallel):
    """Replaces the README's region between the scale's two marker lines with the verdict table (its
    claims linked to the results page's sections when there is one), the command, the dates and the
    time of each stage (on CORES cores, PARALLEL jobs at a time)."""
    scale = rep.plan.get("scale", "?")
    begin, end = readme_markers(scale)
    with open(readme) as f:
        text = f.read()
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        sys.exit(f"report: {readme} has no region for the {scale} verdicts; put these two lines where the table "
                 f"goes:\n{begin}\n{end}")
    page = os.path.relpath(os.path.join(docs_dir, "reproduction.md"), os.path.dirname(os.path.abspath(readme))) \
        if docs_dir else None
    per = rep.timings()
    lines = [f"Written by `{command}`, its jobs run {dates}" +
             (f"; every table, figure and the seeds behind each verdict: [its results page]({page})." if page else ".")]
    if per:
        lines.append(f"Time of each stage (its jobs' own seconds, summed, on {cores} cores, {parallel} jobs at a time): "
                     f"{stage_times(per)}.")
    if progress:
        lines.append(progress)
    rows = []
    for (claim, paper, measured, verdict), section in zip(rep.verdicts, rep.sections):
        if page and section:
            claim = f"[{claim}]({page}#{runs.heading_anchor(section)})"
        rows.append([claim, paper, measured, verdict])
    lines.append(markdown_table(VERDICT_COLUMNS, rows))
    runs.write_text_atomically(readme, text[:i + len(begin)] + "\n" + "\n\n".join(lines) + "\n" + text[j:])


def reproduction_report(out, quiet, docs_dir=None, readme=None):
    rep = Reproduction(out)
    doc = Doc(out)
    settings = {}
    toml_path = os.path.join(out, "reproduce.toml")
    if os.path.isfile(toml_path):
        with open(toml_path) as f:
            for line in f:
                if "=" in line and not line.startswith("#"):
                    k, v = line.split("=", 1)
                    settings[k.strip()] = v.strip().strip('"')
    machine = load_json(os.path.join(out, "machine.json")) or {}
    scale = rep.plan.get("scale", "?")
    command = f"lcagent reproduce --{scale}" + (f" --seeds {rep.plan.get('seeds')}" if rep.plan.get("seeds") else "") + \
        (f" --only {','.join(s['name'] for s in rep.plan['stages'])}" if settings.get("only", "[]") != "[]" else "") + \
        f" --out {os.path.basename(os.path.normpath(out))}"
    sections = Doc(out)
    found = rep.sparseness(sections)
    explored = {h: rep.explore(sections, h, found) for h in ("pointer", "grid", "mixture")}
    rep.heads(explored)
    rep.relation(sections, found, explored)
    rep.reuse(sections)
    rep.skills(sections)
    rep.imitation(sections)
    rep.vlm_study(sections)

    doc.h(1, "lcagent: the paper's claims, reproduced")
    ended = sorted(r["ended"][:10] for r in rep.jobs_rows() if r["state"] == "ran" and r.get("ended"))
    dates = (f"{ended[0]} to {ended[-1]}" if ended[0] != ended[-1] else f"on {ended[0]}") if ended else "(none yet)"
    doc.p(f"Written {datetime.date.today().isoformat()} by `{command}` (its jobs run {dates}), lcagent revision "
          f"`{rep.plan.get('revision', '?')}`, "
          f"on {machine.get('cores', '?')} cores ({machine.get('cpu', '?')}), {machine.get('memory_gib', 0):.0f} GiB; "
          f"libtorch {machine.get('libtorch', '?')}, MuJoCo {machine.get('mujoco', '?')}, GL `{machine.get('gl_version', '?')}`.")
    # the revisions that ran the jobs: several where a reproduction went on after a rebuild
    made_by = collections.Counter(r.get("revision", "?") for r in rep.jobs_rows() if r["state"] == "ran")
    if len(made_by) > 1:
        doc.p("**Its jobs ran at several revisions**: " + ", ".join(
            f"`{rev}` ({n} job{'s' if n > 1 else ''})" for rev, n in made_by.most_common()) +
            "; `jobs.csv` names each job's.")
    adopted = {}
    for r in rep.jobs_rows():
        if r["state"] == "adopted":
            adopted.setdefault((r["stage"], r["revision"]), 0)
            adopted[(r["stage"], r["revision"])] += 1
    if adopted:
        doc.p("**Adopted runs**: " + "; ".join(
            f"{n} runs of `{stage}` made earlier by revision `{rev}`" + (
                " (this report's)" if rev == rep.plan.get("revision") else
                ", another revision than this report's, taken with `--adopt-any-revision`")
            for (stage, rev), n in adopted.items()) +
            ". They were taken by an earlier call with `--adopt DIR`, which checks that a run finished and that its "
            "config holds the job's task, rewards, seed, head and flags; the rest ran here.")
    progress = rep.progress()
    if progress:
        doc.p(progress)
    if scale == "quick":
        doc.p("**Quick scale**: in minutes on a laptop only the pointer (object-centric) head learns; the paper's "
              "regime (the prior-free grid head near 10^6 env steps), the VLM study and the trained imitation VLM "
              "are in `--full`.")
    doc.h(2, "Verdicts", "verdicts")
    doc.table(VERDICT_COLUMNS, rep.verdicts)
    doc.h(2, "What the paper did not measure", "beyond")
    doc.bullets(rep.extras or ["Nothing beyond the paper in this report: the oracle, head and closed-loop ablations "
                               "and the held-out gripper are in --full." if scale == "quick" else
                               "Nothing yet: the oracle, head and closed-loop ablations and the held-out gripper "
                               "appear as their runs finish."])
    doc.blocks += sections.blocks
    per = rep.timings()
    if per:
        doc.h(2, "Time", "time")
        doc.table(["stage", "jobs run", "adopted", "failed", "seconds of the jobs run (summed)"],
                  [[s, d["ran"], d["adopted"], d["failed"], f"{d['seconds']:.0f}"] for s, d in per.items()])
    write(doc, out, "lcagent reproduction", quiet)
    if docs_dir:  # the results page of the manual: the same page, its figures beside it
        os.makedirs(docs_dir, exist_ok=True)
        shutil.rmtree(os.path.join(docs_dir, "reproduction_files"), ignore_errors=True)
        runs.write_text_atomically(os.path.join(docs_dir, "reproduction.md"), doc.markdown(docs_dir))
        if not quiet:
            print(f"report: {os.path.join(docs_dir, 'reproduction.md')}", file=sys.stderr)
    if readme:
        write_readme_region(readme, rep, command, dates, progress, docs_dir, machine.get("cores", "?"),
                            settings.get("parallel", "?"))
        if not quiet:
            print(f"report: the {scale} verdicts in {readme}", file=sys.stderr)
    with open(os.path.join(out, "verdicts.txt"), "w") as f:
        for claim, _, measured, verdict in rep.verdicts:
            word = next((w for w in ("holds", "partly", "does not hold", "n/a") if verdict.startswith(w)), verdict)
            f.write(f"  {word:<14} {claim}: {measured}\n")


# ---------------------------------------------------------------------------------------------
# One run, skills or curriculum directory.

def lcagent_bin():
    return os.environ.get("LCAGENT_BIN") or "lcagent"


def run_section(doc, run, name):
    config = load_json(os.path.join(run, "config.json")) or {}
    plan = load_json(os.path.join(run, "plan.json"))
    skills = load_json(os.path.join(run, "skills.json"))
    rows = metrics(run)
    items = [f"seed {config.get('seed', '?')}", f"rewards `{config.get('rewards', '?')}`",
             f"policy head `{config.get('policy', {}).get('head', '?')}`", f"budget {config.get('max_env_steps', 0):,} env steps"]
    doc.p(", ".join(items) + f"; directory `{run}`.")
    if plan:
        doc.p("The plan (the LLM's sub-goals): " + "; ".join(f"{i + 1}. {s}" for i, s in
                                                            enumerate(plan.get("subgoals", []))))
    if skills:
        doc.p("Skills: " + "; ".join(s.get("caption", str(s)) if isinstance(s, dict) else str(s)
                                     for s in (skills.get("skills") or skills.get("goals") or [])))
    if not rows:
        doc.p("No round has finished yet.")
        return rows
    png = os.path.join(doc.files, name + "_curve.png")
    if plot_run.plot(run, png):
        doc.image(png, "Greedy success after each round, and the rewards exploration found (`scripts/plot_run.py`).")
    keys = [k for k in ("round", "env_steps", "eval_success", "mean_success", "min_success", "env_rewards",
                        "subgoal_rewards", "reward_precision", "bc_loss", "wall_s") if k in rows[0]]
    step = max(1, len(rows) // 40)
    shown = rows[::step] + ([rows[-1]] if (len(rows) - 1) % step else [])

    def cell(v):
        return f"{v:.3g}" if isinstance(v, float) else str(v)
    doc.table(keys, [[cell(r[k]) for k in keys] for r in shown])
    return rows


def eval_video(run, folder, episodes):
    """Writes FOLDER/episode_NN/episode.mp4 for the first greedy episodes of a run's policy; False
    (and a line on stderr) when `lcagent eval` fails."""
    if os.path.isfile(os.path.join(folder, "episode_00", "episode.mp4")):
        return True
    cmd = [lcagent_bin(), "eval", run, "--episodes", str(episodes), "--video", folder, "--quiet"]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=600)
    if r.returncode != 0:
        print(f"report: no episode video of {run}: {r.stderr.strip()[-300:]}", file=sys.stderr)
    return r.returncode == 0


def episodes_video(doc, run, name, kind):
    """A few greedy episodes of a trained policy or skills, as video (`lcagent eval --video`, `lcagent run --video`)."""
    if kind == "skills":
        video = os.path.join(doc.files, name + "_episodes.mp4")
        cmd = [lcagent_bin(), "run", "Stack all three objects", "--skills", run, "--episodes", "3", "--video", video,
               "--video-episodes", "3", "--quiet"]
        videos = [(video, "`lcagent run \"Stack all three objects\"` with these skills: 3 episodes")]
    else:
        folder = os.path.join(doc.files, name + "_episodes")
        cmd = [lcagent_bin(), "eval", run, "--episodes", "3", "--video", folder, "--quiet"]
        videos = [(os.path.join(folder, f"episode_{k:02d}", "episode.mp4"),
                   f"Greedy episode {k} of the policy (`lcagent eval --video`)") for k in range(3)]
    try:
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=600)
        for path, caption in videos:
            doc.video(path, caption)
    except (OSError, subprocess.SubprocessError) as e:
        err = getattr(e, "stderr", b"") or b""
        doc.p(f"(No episode video: `{' '.join(cmd[:3])} ...` failed: {err.decode(errors='replace').strip()[-300:] or e}.)")


def run_report(out, quiet):
    doc = Doc(out)
    curriculum = load_json(os.path.join(out, "curriculum.json"))
    if os.path.isfile(os.path.join(out, "skills.json")):
        doc.h(1, f"Skills: {os.path.basename(os.path.normpath(out))}")
        run_section(doc, out, "skills")
        episodes_video(doc, out, "skills", "skills")
        title = "lcagent skills"
    elif curriculum is not None or any(os.path.isfile(os.path.join(out, d, "metrics.csv")) for d in os.listdir(out)):
        doc.h(1, f"Curriculum: {os.path.basename(os.path.normpath(out))}")
        tasks = sorted(d for d in os.listdir(out) if os.path.isfile(os.path.join(out, d, "metrics.csv")))
        table = []
        for t in tasks:
            rows = metrics(os.path.join(out, t))
            table.append([t, len(rows), fmt_steps(runs.steps_to(rows, 0.5)), fmt_steps(runs.steps_to(rows, 0.9)),
                          f"{evaluated(rows)[-1]['eval_success']:.2f}" if evaluated(rows) else "-"])
        doc.table(["task", "rounds", "steps to 50%", "steps to 90%", "final success"], table)
        for t in tasks:
            doc.h(2, t)
            run_section(doc, os.path.join(out, t), t)
        title = "lcagent curriculum"
    elif os.path.isfile(os.path.join(out, "config.json")) and os.path.isfile(os.path.join(out, "metrics.csv")):
        plan = load_json(os.path.join(out, "plan.json")) or {}
        doc.h(1, f"Run: {plan.get('task', os.path.basename(os.path.normpath(out)))}")
        rows = run_section(doc, out, "run")
        if rows and os.path.isfile(os.path.join(out, "policy.safetensors")):
            episodes_video(doc, out, "run", "run")
        title = "lcagent run"
    else:
        sys.exit(f"report: {out} is not a run (config.json and metrics.csv), skills (skills.json), curriculum or "
                 "reproduction (reproduction.json) directory of lcagent")
    doc.p(f"Written {datetime.date.today().isoformat()} by `lcagent report {out}`.")
    write(doc, out, title, quiet)


def write(doc, out, title, quiet):
    for name, text in (("report.md", doc.markdown()), ("report.html", doc.html(title))):
        runs.write_text_atomically(os.path.join(out, name), text)
    if not quiet:
        print(f"report: {os.path.join(out, 'report.html')} and report.md", file=sys.stderr)


def main(argv):
    argv = list(argv[1:])
    def option(name, what):
        if name not in argv:
            return None
        i = argv.index(name)
        if i + 1 >= len(argv):
            sys.exit(f"report: {name} needs {what}")
        value = argv[i + 1]
        del argv[i:i + 2]
        return value
    docs_dir = option("--docs", "a directory")
    readme = option("--readme", "a Markdown file")
    args = [a for a in argv if not a.startswith("--")]
    flags = {a for a in argv if a.startswith("--")}
    if len(args) != 1 or flags - {"--reproduce", "--quiet"}:
        sys.exit(__doc__.strip())
    out = args[0]
    if not os.path.isdir(out):
        sys.exit(f"report: {out} is not a directory")
    if "--reproduce" in flags or os.path.isfile(os.path.join(out, "reproduction.json")):
        if readme and not os.path.isfile(readme):
            sys.exit(f"report: {readme} is not a file (--readme names the Markdown file whose verdicts region to write)")
        reproduction_report(out, "--quiet" in flags, docs_dir, readme)
    elif docs_dir or readme:
        sys.exit("report: --docs and --readme are for a reproduction's directory (lcagent reproduce --out)")
    else:
        run_report(out, "--quiet" in flags)


if __name__ == "__main__":
    main(sys.argv)
