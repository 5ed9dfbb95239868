"""The planner and a run's metrics from Python."""

import math

import pytest

import lcagent


def test_the_template_planner_decomposes_a_stack():
    p = lcagent.plan("Stack the red object on the blue object")
    assert p["backend"] == "template"
    assert p["subgoals"] == ["The robot is grasping the red object", "The red object is on top of the blue object"]
    assert all(s in lcagent.all_captions for s in p["subgoals"])


def test_metrics_reads_a_run_as_numbers(tmp_path):
    (tmp_path / "metrics.csv").write_text("round,env_steps,eval_success,bc_loss\n0,0,0.3,nan\n1,200,,0.5\n")
    rows = lcagent.metrics(str(tmp_path))
    assert rows[0]["round"] == 0 and rows[1]["env_steps"] == 200
    assert rows[0]["eval_success"] == pytest.approx(0.3)
    assert math.isnan(rows[0]["bc_loss"]) and math.isnan(rows[1]["eval_success"])


def test_metrics_of_a_directory_without_a_run_names_it(tmp_path):
    with pytest.raises(FileNotFoundError, match="no metrics.csv"):
        lcagent.metrics(str(tmp_path))
