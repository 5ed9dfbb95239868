"""The lifelong store as a dataset: the same arrays h5py reads, and demos that replay in the env."""

import os
import subprocess

import h5py
import numpy as np
import pytest

import lcagent

LCAGENT = os.environ.get("LCAGENT_BINARY", "")
pytestmark = pytest.mark.skipif(not os.path.isfile(LCAGENT), reason="LCAGENT_BINARY (the lcagent binary) is not set")


@pytest.fixture(scope="module")
def store_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("store")
    subprocess.run([LCAGENT, "train", "--rewards", "oracle", "--steps", "60", "--episodes-per-round", "10",
                    "--eval-episodes", "2", "--actors", "1", "--bc-steps", "2", "--quiet", "--store-images", "true",
                    "--store", str(root / "store"), "--out", str(root / "run")], check=True, capture_output=True)
    return str(root / "store")


def test_demos_hold_what_h5py_reads_in_robomimics_keys(store_dir):
    store = lcagent.Store(store_dir)
    shards = store.shards
    assert shards and all(not s["error"] for s in shards)
    demos = list(store.demos(0, images=True))
    assert len(demos) == shards[0]["demos"]
    with h5py.File(shards[0]["path"], "r") as f:
        for i, demo in enumerate(demos):
            g = f[f"data/demo_{i}"]
            for key in ("actions", "rewards", "dones", "states"):
                assert np.array_equal(demo[key], g[key][()]), key
                assert demo[key].dtype == g[key].dtype, key
            for part in ("obs", "next_obs"):
                for key in g[part]:
                    assert np.array_equal(demo[part][key], g[part][key][()]), (part, key)
            assert demo["attrs"]["num_samples"] == g.attrs["num_samples"]
            assert demo["attrs"]["task"] == g.attrs["task"]


def test_a_demo_replays_in_the_env_rebuilt_from_env_args(store_dir):
    store = lcagent.Store(store_dir)
    env = store.env(cameras=False)
    assert env.horizon == store.env_args["env_kwargs"]["horizon"]
    for demo in list(store)[:3]:
        obs, _ = env.reset(options={"episode_seed": demo["attrs"]["seed"], "task": demo["attrs"]["task"]})
        assert np.array_equal(obs["state"], demo["obs"]["state"][0])
        for t, action in enumerate(demo["actions"]):
            obs, reward, terminated, truncated, _ = env.step(action)
            assert np.allclose(obs["state"], demo["next_obs"]["state"][t], atol=1e-6), t
            assert reward == demo["rewards"][t]


def test_a_directory_that_is_no_store_is_named(tmp_path):
    with pytest.raises(lcagent.Error):
        lcagent.Store(str(tmp_path))
    with pytest.raises(ValueError, match="env_kwargs"):
        lcagent.StackEnv.from_env_args({"env_name": "x"})
