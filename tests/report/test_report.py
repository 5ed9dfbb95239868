"""The report pages end to end: `lcagent report` of a run, `lcagent reproduce` of the cheap stages,
each page loaded in headless Chromium (scripts/check_html.py): every image and video loads, no
script or console error. Needs Debian's chromium (scripts/install-deps.sh installs it)."""
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = os.environ.get("LCAGENT_BINARY", os.path.join(ROOT, "build", "lcagent"))
CHECK = os.path.join(ROOT, "scripts", "check_html.py")


def lcagent(*args, check=True):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True, timeout=600)
    if check and r.returncode != 0:
        raise AssertionError(f"lcagent {' '.join(args)} failed ({r.returncode}):\n{r.stderr[-2000:]}")
    return r


def browser_check(page, tmp_path):
    shot = str(tmp_path / "shot.png")
    r = subprocess.run([sys.executable, CHECK, page, shot, "--json"], capture_output=True, text=True, timeout=300)
    assert r.returncode != 2, "no Chromium: apt-get install chromium (scripts/install-deps.sh has it)"
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert os.path.getsize(shot) > 10000, "the screenshot is empty"
    return result


def self_contained(page):
    with open(page) as f:
        text = f.read()
    sources = re.findall(r'\bsrc="([^"]*)"', text)
    assert sources, "no figure or video in the page"
    assert all(s.startswith("data:") for s in sources), [s[:60] for s in sources if not s.startswith("data:")]
    assert "<link" not in text and "http://" not in text and "https://" not in text
    return text


def test_a_runs_report_shows_its_curve_table_and_episodes_and_loads_in_chromium(tmp_path):
    run = tmp_path / "run"
    shutil.copytree(os.path.join(ROOT, "assets", "models", "policy_stack"), run)
    lcagent("report", str(run))
    md = (run / "report.md").read_text()
    assert md.startswith("# Run: Stack the red object on the blue object")
    assert "| round | env_steps | eval_success |" in md
    assert "report_files/run_curve.png" in md
    self_contained(str(run / "report.html"))
    result = browser_check(str(run / "report.html"), tmp_path)
    assert result["images"] == 1 and result["videos"] == 3, result


def test_reproduce_runs_the_skills_and_imitation_stages_writes_verdicts_and_resumes(tmp_path):
    out = tmp_path / "report"
    r = lcagent("reproduce", "--only", "skills,imitation", "--out", str(out), "--json")
    result = json.loads(r.stdout)
    assert [j["state"] for j in result["jobs"]] == ["ran"] * 3, result["jobs"]
    for name in ("reproduce.toml", "machine.json", "reproduction.json", "jobs.csv", "bin/lcagent", "bin/REVISION"):
        assert (out / name).exists(), name
    machine = json.loads((out / "machine.json").read_text())
    assert machine["cores"] >= 1 and machine["libtorch"] and machine["mujoco"] and "gl_version" in machine
    md = (out / "report.md").read_text()
    assert "## Verdicts" in md
    rows = [l for l in md.splitlines() if l.startswith("| Learned skills scheduled") or l.startswith("| Imitation of")]
    assert len(rows) == 2, md
    assert all(re.search(r"\| (holds|partly|does not hold)[^|]*\|$", row) for row in rows), rows
    page = self_contained(str(out / "report.html"))
    assert 'class="holds"' in page or 'class="partly"' in page or 'class="fails"' in page
    check = browser_check(str(out / "report.html"), tmp_path)
    assert check["videos"] == 2 and check["images"] == 1, check  # the run's episodes, the imitation; its strip

    again = json.loads(lcagent("reproduce", "--only", "skills,imitation", "--out", str(out), "--json").stdout)
    assert [j["state"] for j in again["jobs"]] == ["done before"] * 3

    # The manual's results page: the same page, its figures copied beside it, no link out of it.
    docs = tmp_path / "docs"
    lcagent("report", str(out), "--docs", str(docs))
    page = (docs / "reproduction.md").read_text()
    assert "## Verdicts" in page and "Written " in page
    links = re.findall(r"\]\(([^)]*)\)", page)
    assert links and all(l.startswith("reproduction_files/") and (docs / l).is_file() for l in links), links
    r = lcagent("report", str(out / "skills"), "--docs", str(docs), check=False)
    assert r.returncode != 0 and "not a reproduction" in r.stderr, r.stderr

    # The README's verdicts: the region between its markers is rewritten, the rest kept, each claim
    # linked to its section of the results page.
    readme = tmp_path / "README.md"
    begin = "<!-- verdicts: lcagent reproduce quick, begin (lcagent report --readme writes these lines) -->"
    end = "<!-- verdicts: lcagent reproduce quick, end -->"
    readme.write_text(f"# top\n\n{begin}\nold table\n{end}\n\nbelow\n")
    lcagent("report", str(out), "--docs", str(docs), "--readme", str(readme))
    text = readme.read_text()
    assert text.startswith(f"# top\n\n{begin}\n") and text.endswith(f"{end}\n\nbelow\n") and "old table" not in text
    anchors = re.findall(r"\]\(docs/reproduction\.md#([^)]+)\)", text)
    headings = {re.sub(r"[^\w\- ]", "", l[3:].strip().lower()).replace(" ", "-")
                for l in page.splitlines() if l.startswith("## ")}
    assert len(anchors) == 2 and set(anchors) <= headings, (anchors, headings)
    assert "Time of each stage" in text and "Written by `lcagent reproduce --quick" in text, text
    readme.write_text("no markers\n")
    r = lcagent("report", str(out), "--readme", str(readme), check=False)
    assert r.returncode != 0 and begin in r.stderr and readme.read_text() == "no markers\n", r.stderr

    # A page written part way through says so, and names what is not finished.
    assert "In progress" not in md
    plan = json.loads((out / "reproduction.json").read_text())
    last = [s for s in plan["stages"] if s["name"] == "imitation"][0]["jobs"][-1]["id"]
    (out / (last + ".json")).rename(out / (last + ".json.aside"))
    lcagent("report", str(out))
    md = (out / "report.md").read_text()
    assert "**In progress**: 2 of 3 jobs done. Not finished: `imitation` (1 of 2 jobs)" in md, md


def test_bad_input_is_refused_with_the_fix(tmp_path):
    r = lcagent("reproduce", "--only", "explore-pointr", "--out", str(tmp_path / "x"), check=False)
    assert r.returncode != 0 and "did you mean 'explore-pointer'" in r.stderr, r.stderr
    assert not (tmp_path / "x").exists(), "nothing is written for a refused plan"
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    r = lcagent("reproduce", "--only", "skills", "--out", str(other), check=False)
    assert r.returncode != 0 and "not a reproduction" in r.stderr, r.stderr
    assert sorted(p.name for p in other.iterdir()) == ["notes.txt"], "nothing is written into it"
    (tmp_path / "empty").mkdir()
    r = lcagent("report", str(tmp_path / "empty"), check=False)
    assert r.returncode != 0 and "is not a run" in r.stderr, r.stderr
    r = lcagent("report", str(tmp_path / "missing"), check=False)
    assert r.returncode != 0
    # --readme names a file that is there, and a reproduction to take its verdicts from.
    r = lcagent("report", str(other), "--readme", str(tmp_path / "no_README.md"), check=False)
    assert r.returncode != 0 and "no_README.md" in r.stderr, r.stderr
    readme = tmp_path / "README.md"
    readme.write_text("mine\n")
    r = lcagent("report", str(other), "--readme", str(readme), check=False)
    assert r.returncode != 0 and "not a reproduction" in r.stderr and readme.read_text() == "mine\n", r.stderr


def test_the_oracle_line_names_the_head_as_the_limit_when_no_reward_source_gets_there():
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import report  # noqa: E402  (the report writer's own function, without a run)

    def run(*success):
        return [{"env_steps": 1000 * (i + 1), "eval_success": s, "env_rewards": 0} for i, s in enumerate(success)]
    stuck = {"vlm": [run(0.0, 0.02)], "oracle": [run(0.0, 0.01)]}
    line = report.oracle_ablation("grid", "Stack all three objects", 0.5, [None], stuck)
    assert "neither true captions nor ours reach 50%" in line and "0.01 against 0.02" in line, line
    learns = {"vlm": [run(0.2, 0.6)], "oracle": [run(0.6, 0.9)]}
    line = report.oracle_ablation("mixture", "Stack all three objects", 0.5, [2000], learns)
    assert "true captions reach 50% at 1,000 env steps, ours at 2,000" in line and "cost steps" in line, line


def test_where_neither_method_reaches_the_level_the_verdict_says_what_each_reached_by_the_end():
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import report  # noqa: E402

    def run(end_steps, success, rewards):
        return [{"env_steps": 1, "eval_success": 0.0, "env_rewards": 0},
                {"env_steps": end_steps, "eval_success": success, "env_rewards": rewards}]
    by = {"vlm": [run(100898, 0.18, 671), run(100540, 0.09, 1516)], "env": [run(100070, 0.02, 199), []]}
    line = report.end_figures(by)
    assert line == ("at the end of the runs (up to 100,898 env steps) final success ours 0.18, 0.09, baseline 0.02; "
                    "env rewards seen ours 671, 1,516, baseline 199"), line
