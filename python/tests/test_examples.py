"""Every script of examples/python/ runs to its end and prints what it promises."""

import os
import subprocess
import sys

import pytest

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python")
SCRIPTS = ["random_policy.py", "score_frame.py"]  # each has a test below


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

