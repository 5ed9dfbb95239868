"""Bad input becomes a Python exception naming the argument; nothing crashes the interpreter."""

import numpy as np
import pytest

import lcagent


@pytest.fixture(scope="module")
def env():
    return lcagent.StackEnv(cameras=False)


@pytest.mark.parametrize("action, kind, words", [
    ([0.0, 0.0, 0.0], ValueError, "shape \\(2,\\)"),
    (np.zeros((2, 1)), ValueError, "shape \\(2,\\)"),
    (0.1, ValueError, "shape \\(2,\\)"),
    (["a", "b"], TypeError, "numbers"),
    ([0.5, 0.0], ValueError, "x = 0.5 lies outside the workspace"),
    ([0.0, float("nan")], ValueError, "y = nan lies outside"),
])
def test_a_bad_action_is_refused_naming_it(env, action, kind, words):
    env.reset(seed=0)
    with pytest.raises(kind, match=words):
        env.step(action)


def test_a_non_contiguous_action_is_read_correctly(env):
    env.reset(seed=0)
    strided = np.array([[0.01, 9.0], [0.02, 9.0]])[:, 0]  # a strided view of (0.01, 0.02)
    assert not strided.flags.c_contiguous
    env.step(strided)


def test_a_bad_task_is_the_libraries_error_with_its_message():
    with pytest.raises(lcagent.Error, match="purple"):
        lcagent.StackEnv("Stack the purple object on the blue object", cameras=False)
    assert issubclass(lcagent.Error, RuntimeError)


@pytest.mark.parametrize("kwargs", [{"width": 0}, {"height": -3}, {"horizon": 2.5}])
def test_bad_sizes_are_refused(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        lcagent.StackEnv(cameras=False, **kwargs)


def test_a_bad_instruction_is_an_error():
    with pytest.raises(lcagent.Error):
        lcagent.plan("   ")
    with pytest.raises(TypeError):
        lcagent.plan(42)
