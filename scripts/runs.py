"""What the Python scripts in scripts/ share about lcagent's run directories: reading a metrics.csv
by its header, the steps to a success level, an atomic text write and GitHub's heading anchors.
Import it from a script in scripts/ (Python puts the running script's folder first on sys.path):

    import runs
    rows = runs.read_metrics(os.path.join(run, "metrics.csv"))

metrics.csv columns, as the C++ code writes them (one row per round):
- a task run (`lcagent train`, a curriculum's task; VisitMetricsColumns, src/agent/round_metrics.h):
  TASK_COLUMNS below.
- a skill run (`lcagent train-skills`; VisitMetricsColumns with the skills' slugs, src/agent/round_metrics.h): SKILL_COLUMNS
  below, with success_<slug> repeated once per skill in goal order (slug: SkillSlug, src/skills/skills.cc).
"""
import csv
import io
import os
import re

TASK_COLUMNS = ("round", "env_steps", "episodes", "buffer_samples", "buffer_prefixes", "env_rewards",
                "subgoal_rewards", "subgoal_rewards_true", "subgoal_missed", "reward_precision", "eval_success",
                "bc_loss", "collect_s", "infer_s", "bc_s", "eval_s", "wall_s", "collect_env_s", "collect_render_s",
                "collect_embed_s", "collect_policy_s", "store_s", "checkpoint_s")
SKILL_COLUMNS = ("round", "env_steps", "episodes", "buffer_samples", "buffer_prefixes", "env_rewards",
                 "subgoal_rewards", "subgoal_rewards_true", "reward_precision", "mean_success", "min_success",
                 "success_<slug>...", "bc_loss", "collect_s", "infer_s", "bc_s", "eval_s", "wall_s",
                 "collect_env_s", "collect_render_s", "collect_embed_s", "collect_policy_s", "store_s", "checkpoint_s")
# Runs written before the last six columns (collect_env_s .. checkpoint_s) lack them: read_metrics
# reads by the header, so such rows simply have no such keys.

_INT = re.compile(r"[+-]?[0-9]+\Z")


def _value(cell):
    """A cell as a number where it is one: '12' -> 12, '0.5' -> 0.5, 'nan' -> nan, '1e+06' -> 1e6;
    anything else stays the string it is."""
    if _INT.match(cell):
        return int(cell)
    try:
        return float(cell)
    except ValueError:
        return cell


def read_metrics(path):
    """The rows of a metrics.csv, first round first, each a dict keyed by the header's column names
    with the cells converted by _value (integers stay int; the C++ code's floats, 'nan' included,
    become float). A file with a header and no rows yet (a run just started) gives [].
    Raises FileNotFoundError when the file is missing and ValueError when it has no header or a row
    does not fit it, except an unfinished last line (no newline, not the header's number of cells: a row
    being appended as we read), which is left out."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such metrics file (not a run directory of lcagent, or the run "
                                "never started)")
    with open(path, newline="") as f:
        text = f.read()
    lines = [(n + 1, cells) for n, cells in enumerate(csv.reader(io.StringIO(text)))]
    if not lines or not any(c.strip() for c in lines[0][1]):
        raise ValueError(f"{path}: empty metrics file (no header line)")
    (_, header), body = lines[0], lines[1:]
    if body and not text.endswith(("\n", "\r")) and len(body[-1][1]) != len(header):
        body.pop()
    rows = []
    for n, cells in body:
        if not cells:
            continue
        if len(cells) != len(header):
            raise ValueError(f"{path}: line {n} has {len(cells)} cells, its header {len(header)}")
        rows.append({k: _value(v) for k, v in zip(header, cells)})
    return rows


def write_text_atomically(path, text):
    """PATH holds TEXT or what it held before, never half of it (written beside, then renamed)."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def heading_anchor(heading):
    """The anchor GitHub gives a Markdown heading: lower case, punctuation dropped, spaces as
    hyphens (a repeated heading's -1, -2 are the caller's)."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def steps_to(rows, level, key="eval_success"):
    """env_steps of the first row (metrics.csv rows, read_metrics) whose KEY, the greedy success,
    is at least LEVEL; None when no row reaches it. Rows without an evaluation (nan: --eval-every)
    never count."""
    return next((r["env_steps"] for r in rows if isinstance(r.get(key), (int, float)) and r[key] >= level), None)
