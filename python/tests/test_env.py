"""StackEnv against the checks gymnasium.utils.env_checker.check_env makes (Gymnasium itself is not
in Debian 12, so each check is written out here)."""

import inspect

import numpy as np
import pytest

import lcagent
from lcagent import spaces


@pytest.fixture(scope="module")
def env():
    e = lcagent.StackEnv("Stack the red object on the blue object", width=64, height=64)
    yield e
    e.close()


def equal(a, b):
    """gymnasium.utils.env_checker.data_equivalence: the same type, keys, dtypes and values."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


def test_spaces_are_a_dict_of_the_state_and_both_views_and_a_box_of_the_point(env):
    assert isinstance(env.observation_space, spaces.Dict)
    assert list(env.observation_space.keys()) == ["state", "front_left", "front_right"]
    assert env.observation_space["state"].shape == (15,) and env.observation_space["state"].dtype == np.float32
    assert env.observation_space["front_left"].shape == (64, 64, 3)
    assert env.observation_space["front_left"].dtype == np.uint8
    assert isinstance(env.action_space, spaces.Box)
    assert env.action_space.shape == (2,) and env.action_space.dtype == np.float32
    assert np.all(env.action_space.low < 0) and np.all(env.action_space.high > 0)


def test_reset_takes_seed_and_options_by_keyword_and_returns_obs_and_info(env):
    params = inspect.signature(env.reset).parameters
    assert "seed" in params and params["seed"].default is None
    assert "options" in params and params["options"].default is None
    obs, info = env.reset(seed=3, options={})
    assert isinstance(info, dict)
    assert env.observation_space.contains(obs), obs
    assert info["task"] == "Stack the red object on the blue object"
    assert isinstance(info["captions"], list)


def test_reset_with_a_seed_is_deterministic_and_without_one_goes_on_drawing(env):
    obs1, _ = env.reset(seed=123)
    state_after_123 = env.np_random.bit_generator.state
    obs2, _ = env.reset(seed=123)
    assert equal(obs1, obs2)
    assert env.np_random.bit_generator.state == state_after_123
    obs3, _ = env.reset()  # no seed: the generator goes on
    assert not equal(obs1["state"], obs3["state"])
    obs4, _ = env.reset(seed=456)
    assert not np.array_equal(obs1["state"], obs4["state"])


def test_step_returns_the_five_tuple_with_its_types(env):
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    assert isinstance(reward, float)
    assert isinstance(terminated, bool) and isinstance(truncated, bool)
    assert isinstance(info, dict) and info["primitive"] in ("pick", "place", "pick_nothing")


def test_step_is_deterministic_from_one_seed(env):
    action = np.array([0.01, -0.02], dtype=np.float32)
    runs = []
    for _ in range(2):
        env.reset(seed=7)
        runs.append(env.step(action))
    for a, b in zip(*runs):
        assert equal(a, b)


def test_an_episode_ends_truncated_at_the_horizon_and_needs_a_reset():
    e = lcagent.StackEnv(cameras=False, horizon=3)
    assert list(e.observation_space.keys()) == ["state"]
    e.reset(seed=1)
    e.action_space.seed(1)
    ends = [e.step(e.action_space.sample())[2:4] for _ in range(3)]
    assert ends[-1] in ((False, True), (True, False))
    with pytest.raises(RuntimeError, match="reset"):
        e.step([0.0, 0.0])


def test_an_expert_stack_is_rewarded_and_terminates():
    """Pick the red cube where the state says it is, place it on the blue one: reward 1, terminated."""
    e = lcagent.StackEnv(cameras=False)
    obs, _ = e.reset(seed=2)
    red, blue = obs["state"][0:2], obs["state"][6:8]
    _, r1, t1, _, info1 = e.step(red)
    assert info1["primitive"] == "pick" and not t1 and r1 == 0.0
    _, r2, t2, tr2, info2 = e.step(blue)
    assert info2["primitive"] == "place"
    assert (r2, t2, tr2) == (1.0, True, False)
    assert "The red object is on top of the blue object" in info2["captions"]


def test_render_gives_both_views_side_by_side(env):
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (64, 128, 3)
    obs = env.step(env.action_space.sample())[0]
    frame = env.render()
    assert np.array_equal(frame[:, :64], obs["front_left"]) and np.array_equal(frame[:, 64:], obs["front_right"])
    assert frame.std() > 0  # a scene, not a blank image


def test_images_reach_numpy_without_a_copy(env):
    obs, _ = env.reset(seed=0)
    image = obs["front_left"]
    assert not image.flags.owndata and image.base is not None  # a view of the C++ buffer
    assert image.flags.c_contiguous


def test_a_render_mode_other_than_rgb_array_is_refused():
    with pytest.raises(ValueError, match="render_mode"):
        lcagent.StackEnv(render_mode="human")


def test_options_change_the_task():
    e = lcagent.StackEnv(cameras=False)
    _, info = e.reset(seed=0, options={"task": "Grasp the green object"})
    assert info["task"] == "Grasp the green object" and e.task == "Grasp the green object"
    with pytest.raises(ValueError, match="unknown reset option"):
        e.reset(options={"colour": "red"})


def test_envs_made_on_one_thread_step_and_render_on_others():
    """An env belongs to one thread at a time, not to the thread that made it (the GIL is released
    while it steps, so several run at once)."""
    import threading

    envs = [lcagent.StackEnv(width=32, height=32) for _ in range(2)]
    frames, errors = {}, []

    def work(k):
        try:
            envs[k].reset(seed=k)
            envs[k].step(envs[k].action_space.sample())
            frames[k] = envs[k].render()
        except Exception as e:  # reported below, on the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert all(f.shape == (32, 64, 3) for f in frames.values())
    envs[0].render()  # and back on the main thread
