"""A trained task run's policy from Python: actions on the grid, greedy and sampled, and bad input."""

import os
import subprocess

import numpy as np
import pytest

import lcagent

LCAGENT = os.environ.get("LCAGENT_BINARY", "")
pytestmark = pytest.mark.skipif(not os.path.isfile(LCAGENT), reason="LCAGENT_BINARY (the lcagent binary) is not set")


@pytest.fixture(scope="module")
def policy(tmp_path_factory):
    run = str(tmp_path_factory.mktemp("run") / "stack")
    subprocess.run([LCAGENT, "train", "--rewards", "oracle", "--steps", "200", "--episodes-per-round", "20",
                    "--eval-episodes", "2", "--actors", "1", "--bc-steps", "8", "--quiet", "--out", run],
                   check=True, capture_output=True)
    return lcagent.Policy.load(run)


def test_the_policy_knows_its_run(policy):
    assert policy.task == "Stack the red object on the blue object"
    assert policy.subgoals == lcagent.plan(policy.task)["subgoals"]
    assert policy.goal.dtype == np.float32 and np.linalg.norm(policy.goal) == pytest.approx(1.0, abs=1e-5)
    assert policy.round >= 1


def test_actions_are_cell_centres_in_the_workspace_and_greedy_is_deterministic(policy):
    env = lcagent.StackEnv(policy.task, cameras=False)
    obs, _ = env.reset(seed=4)
    a = policy.act(obs)
    assert a.shape == (2,) and a.dtype == np.float32
    assert env.action_space.contains(a)
    pitch = 2 * 0.17 / policy.grid
    assert np.allclose((a + 0.17) / pitch % 1, 0.5, atol=1e-4)  # the centre of a cell
    assert np.array_equal(policy.act(obs["state"]), a)
    sampled = {tuple(policy.act(obs, greedy=False, epsilon=1.0, seed=s)) for s in range(20)}
    assert len(sampled) > 1  # uniform cells differ
    assert policy.act(obs, greedy=False, seed=3).tolist() == policy.act(obs, greedy=False, seed=3).tolist()
    # A whole episode acting greedily runs to its end.
    for _ in range(env.horizon):
        obs, reward, terminated, truncated, _ = env.step(policy.act(obs))
        if terminated or truncated:
            break
    assert terminated or truncated


def test_bad_states_and_goals_are_refused_naming_them(policy):
    with pytest.raises(ValueError, match=r"state must have shape \(15,\), got shape \(14,\)"):
        policy.act(np.zeros(14, np.float32))
    with pytest.raises(TypeError, match="state must be real numbers"):
        policy.act(np.array(["a"] * 15))
    with pytest.raises(ValueError, match="goal must have shape"):
        policy.act(np.zeros(15, np.float32), goal=np.zeros(3, np.float32))


def test_a_directory_that_is_no_run_is_named(tmp_path):
    with pytest.raises(lcagent.Error):
        lcagent.Policy.load(str(tmp_path))


def test_the_shipped_stack_policy_loads_by_default_and_stacks():
    policy = lcagent.Policy.load()  # assets/models/policy_stack
    assert policy.task == "Stack the red object on the blue object"
    env = lcagent.StackEnv(policy.task, cameras=False)
    solved = 0
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        for _ in range(5):
            obs, reward, terminated, truncated, _ = env.step(policy.act(obs))
            if terminated or truncated:
                break
        solved += terminated
    assert solved >= 4
