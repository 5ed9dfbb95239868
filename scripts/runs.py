"""What the Python scripts in scripts/ share about lcagent's run directories: reading a metrics.csv
by its header, the C++ code's slugs, and the drivers' run-directory layout. Import it from a script
in scripts/ (Python puts the running script's folder first on sys.path):

    import runs
    rows = runs.read_metrics(os.path.join(run, "metrics.csv"))

metrics.csv columns, as the C++ code writes them (one row per round):
- a task run (`lcagent train`, a curriculum's task; VisitMetricsColumns, src/agent/round_metrics.h):
  TASK_COLUMNS below.
- a skill run (`lcagent train-skills`; VisitMetricsColumns with the skills' slugs, src/agent/round_metrics.h): SKILL_COLUMNS
  below, with success_<slug> repeated once per skill in goal order (slug: SkillSlug, slug() here).
"""
import csv
import glob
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


# The C++ code's slugs. A caption's: SkillSlug (src/skills/skills.cc) of the caption that TryParseCaption
# (src/core/caption.cc) reads; any other text's (a task, a command): TaskSlug (src/agent/curriculum.cc).
# Bytes are read as the C++ code reads them in the C locale: only ASCII letters and digits are
# letters, only " \t\n\v\f\r" spaces.
_SPACE = " \t\n\v\f\r"
_COLORS = ("red", "green", "blue")
_TASK_STOP_WORDS = ("the", "object", "objects", "a")


def _ascii_lower(s):
    return "".join(c.lower() if "A" <= c <= "Z" else c for c in s)


def _words(text):
    return [w for w in re.split("[" + re.escape(_SPACE) + "]+", text) if w]


def caption_slug(text):
    """SkillSlug of the caption TEXT ("The robot is grasping the green object" -> "grasp_green",
    "The red object is on top of the blue object" -> "red_on_blue"), read as TryParseCaption reads it
    (any case and spacing, an optional final period); None when TEXT is not one of the 9 captions."""
    t = _ascii_lower(text.strip(_SPACE))
    if t.endswith("."):
        t = t[:-1]
    w = _words(t)
    if len(w) == 7 and w[:4] == ["the", "robot", "is", "grasping"] and w[4] == "the" and w[5] in _COLORS \
            and w[6] == "object":
        return f"grasp_{w[5]}"
    if (len(w) == 10 and w[0] == "the" and w[1] in _COLORS and w[2:8] == ["object", "is", "on", "top", "of", "the"]
            and w[8] in _COLORS and w[9] == "object" and w[1] != w[8]):
        return f"{w[1]}_on_{w[8]}"
    return None


def task_slug(text):
    """TaskSlug of TEXT: each word kept to its ASCII letters and digits, lower-cased; the words "the",
    "object", "objects", "a" and empty ones dropped; joined by "_"; "task" when nothing is left.
    "Stack the red object on the blue object" -> "stack_red_on_blue"."""
    kept = []
    for w in _words(text):
        w = _ascii_lower("".join(c for c in w if c.isascii() and c.isalnum()))
        if w and w not in _TASK_STOP_WORDS:
            kept.append(w)
    return "_".join(kept) or "task"


def slug(text):
    """The slug the C++ code gives a caption or a task text: caption_slug where TEXT is a caption,
    else task_slug."""
    return caption_slug(text) or task_slug(text)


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


# The drivers' layout of training runs: TASK_DIR/<rewards>_seed<S>/ (the reproduction's explore/<head>/<task>/...,
# regime_results.sh: OUT/grid/<task>/...), with the driver's `lcagent train --json` output beside it
# in <rewards>_seed<S>.json.

def run_dir(task_dir, rewards, seed):
    """TASK_DIR/<rewards>_seed<seed>."""
    return os.path.join(task_dir, f"{rewards}_seed{seed}")


def seed_runs(task_dir):
    """[(rewards, seed, metrics.csv path)] of the runs under TASK_DIR with a metrics.csv, by path;
    the seed is the string of the directory name."""
    found = []
    for path in sorted(glob.glob(os.path.join(task_dir, "*_seed*", "metrics.csv"))):
        rewards, seed = os.path.basename(os.path.dirname(path)).rsplit("_seed", 1)
        found.append((rewards, seed, path))
    return found


def steps_to(rows, level, key="eval_success"):
    """env_steps of the first row (metrics.csv rows, read_metrics) whose KEY, the greedy success,
    is at least LEVEL; None when no row reaches it. Rows without an evaluation (nan: --eval-every)
    never count."""
    return next((r["env_steps"] for r in rows if isinstance(r.get(key), (int, float)) and r[key] >= level), None)
