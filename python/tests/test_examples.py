"""Every script of examples/python/ runs to its end and prints what it promises."""

import os
import subprocess
import sys

import pytest

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python")
SCRIPTS = ["random_policy.py", "read_store.py", "run_policy.py", "run_skills.py", "score_frame.py"]  # each has a test below


def run(script, *args):
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_every_example_is_listed_here():
    assert sorted(f for f in os.listdir(EXAMPLES) if f.endswith(".py")) == sorted(SCRIPTS)


def test_random_policy():
    out = run("random_policy.py", "--episodes", "2")
    assert "episode 1:" in out and "episodes solved by chance" in out


def test_score_frame():
    out = run("score_frame.py")
    lines = [l for l in out.splitlines() if "The red object is on top of the blue object" in l]
    assert lines and lines[0].split()[1:3] == ["yes", "yes"], out  # the VLM and the annotator agree



@pytest.mark.skipif(not os.path.isfile(os.environ.get("LCAGENT_BINARY", "")), reason="LCAGENT_BINARY is not set")
def test_run_skills(tmp_path):
    d = str(tmp_path / "skills")
    subprocess.run([os.environ["LCAGENT_BINARY"], "train-skills", "--rewards", "oracle", "--steps", "30",
                    "--episodes-per-round", "10", "--eval-episodes", "2", "--actors", "1", "--bc-steps", "2", "--quiet",
                    "--out", d], check=True, capture_output=True)
    out = run("run_skills.py", d, "Stack the red object on the blue object", "--episodes", "2")
    assert "episode 1:" in out and "success" in out


@pytest.mark.skipif(not os.path.isfile(os.environ.get("LCAGENT_BINARY", "")), reason="LCAGENT_BINARY is not set")
def test_run_policy_and_read_store(tmp_path):
    subprocess.run([os.environ["LCAGENT_BINARY"], "train", "--rewards", "oracle", "--steps", "60",
                    "--episodes-per-round", "10", "--eval-episodes", "2", "--actors", "1", "--bc-steps", "2", "--quiet",
                    "--store", str(tmp_path / "store"), "--out", str(tmp_path / "run")], check=True, capture_output=True)
    out = run("run_policy.py", str(tmp_path / "run"), "--episodes", "2")
    assert "episode 1:" in out and "greedy success" in out
    out = run("read_store.py", str(tmp_path / "store"))
    assert "Stack the red object on the blue object:" in out and "the same final state as stored" in out
