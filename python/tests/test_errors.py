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


def random_arrays(rng, n):
    """Arrays of random dtypes, shapes (0-3 dimensions, 0-5 long), strides and values (NaN, inf,
    huge), the inputs a fuzzer would try at the module's array arguments."""
    dtypes = [np.float32, np.float64, np.float16, np.int8, np.int64, np.uint8, np.bool_, np.complex64, object, "U3"]
    for _ in range(n):
        shape = tuple(int(rng.integers(0, 6)) for _ in range(int(rng.integers(0, 4))))
        values = rng.choice([0.0, 1.0, -1.0, 0.1, 1e30, -1e30, np.nan, np.inf, 255.0], size=shape)
        dtype = dtypes[int(rng.integers(len(dtypes)))]
        try:
            with np.errstate(invalid="ignore", over="ignore"):
                a = np.asarray(values).astype(dtype)
        except (ValueError, OverflowError):
            continue
        if a.ndim and rng.integers(2):
            a = np.repeat(a, 2, axis=0)[::2]  # a strided view
        yield a


def test_random_arrays_give_python_exceptions_never_a_crash(env):
    """Whatever array reaches step(), Detector.scores() or a shape check, the outcome is a result or
    a ValueError / TypeError / lcagent.Error: the interpreter survives (a crash ends this test)."""
    rng = np.random.default_rng(0)
    detector = lcagent.Detector()
    outcomes = set()
    for a in random_arrays(rng, 300):
        env.reset(seed=0)
        for call in (lambda: env.step(a), lambda: detector.scores(a, ["The robot is grasping the red object"])):
            try:
                call()
                outcomes.add("ok")
            except (ValueError, TypeError, lcagent.Error) as e:
                outcomes.add(type(e).__name__)
    assert {"ValueError", "TypeError"} <= outcomes
