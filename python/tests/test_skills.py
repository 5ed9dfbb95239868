"""Learned skills from Python: the scheduler gives what `lcagent run` gives, and bad input is refused."""

import json
import os
import subprocess

import pytest

import lcagent

LCAGENT = os.environ.get("LCAGENT_BINARY", "")
SMALL = ["--rewards", "oracle", "--episodes-per-round", "10", "--eval-episodes", "2", "--actors", "1", "--bc-steps", "2",
         "--seed", "2", "--quiet"]
COMMAND = "Stack the red object on the blue object"

pytestmark = pytest.mark.skipif(not os.path.isfile(LCAGENT), reason="LCAGENT_BINARY (the lcagent binary) is not set")


def lcagent_cli(*args):
    return subprocess.run([LCAGENT, *args], check=True, capture_output=True, text=True).stdout


@pytest.fixture(scope="module")
def skills_dir(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("skills") / "all")
    lcagent_cli("train-skills", "--steps", "60", *SMALL, "--out", d)
    return d


def test_a_command_runs_as_lcagent_run_runs_it(skills_dir):
    skills = lcagent.Skills.load(skills_dir)
    assert len(skills.skills) == 9 and COMMAND not in skills.skills
    got = skills.run(COMMAND, episodes=3, seed=5)
    want = json.loads(lcagent_cli("run", COMMAND, "--skills", skills_dir, "--episodes", "3", "--seed", "5", "--json",
                                  "--quiet"))
    for key in ("plan", "success", "failures", "mean_steps", "task"):
        assert got[key] == want[key], key
    assert 0.0 <= got["success"] <= 1.0 and got["episodes"] == 3


def test_every_step_is_reported_on_request(skills_dir):
    r = lcagent.Skills(skills_dir).run(COMMAND, steps=True, recover=True)
    assert r["mode"] == "closed-loop"
    steps = r["episode_log"][0]["steps"]
    assert steps and {"skill", "vlm_scores", "annotator", "events"} <= steps[0].keys()


def test_a_skill_never_learned_is_named(tmp_path):
    d = str(tmp_path / "grasp_red")
    lcagent_cli("train-skills", "--skills", "The robot is grasping the red object", "--steps", "30", *SMALL, "--out", d)
    with pytest.raises(lcagent.Error, match="The red object is on top of the blue object"):
        lcagent.Skills(d).run(COMMAND)


def test_bad_arguments_are_refused(skills_dir, tmp_path):
    with pytest.raises(lcagent.Error, match="not a skills directory"):
        lcagent.Skills(str(tmp_path))
    skills = lcagent.Skills(skills_dir)
    with pytest.raises(ValueError, match="episodes"):
        skills.run(COMMAND, episodes=0)
    with pytest.raises(TypeError):
        skills.run(7)
    with pytest.raises(lcagent.Error, match="refused"):
        skills.run("Juggle the red object")


def test_a_demonstration_video_is_imitated_as_lcagent_imitate_does(skills_dir, tmp_path):
    video = str(tmp_path / "demo.mp4")
    lcagent_cli("demo-video", "--command", COMMAND, "--embodiment", "tool", "--seed", "7", "--out", video, "--quiet")
    got = lcagent.imitate(video, skills_dir, episodes=2)
    assert got["sequence"] == lcagent.plan(COMMAND)["subgoals"]  # the tool's video reads exactly
    want = json.loads(lcagent_cli("imitate", "--skills", skills_dir, "--video", video, "--episodes", "2", "--json",
                                  "--quiet"))
    for key in ("sequence", "task", "matched", "demo_final_on_top", "initial"):
        assert got[key] == want[key], key
    assert len(got["reproductions"]) == 2
    with pytest.raises(lcagent.Error, match="video"):
        lcagent.imitate(str(tmp_path / "missing.mp4"), skills_dir)


def test_the_shipped_skills_load_by_default_and_schedule_a_stack():
    skills = lcagent.Skills.load()  # assets/models/skills
    assert len(skills.skills) == 9
    result = skills.run("Stack the green object on the red object", episodes=3, recover=True)
    assert result["success"] >= 2 / 3
