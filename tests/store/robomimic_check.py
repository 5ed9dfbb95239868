#!/usr/bin/python3
"""Opens an HDF5 file the way robomimic's SequenceDataset opens its datasets, and checks the
attribute types robomimic (and h5py users) rely on. Exits 0 when the file passes, 1 with one line
naming the first problem otherwise.

    /usr/bin/python3 tests/store/robomimic_check.py FILE.hdf5 [--demos N]
        [--image-keys front_left_image,front_right_image --image-size 128]

Run by tests/store/lifelong_store_test.cc on an exported store and on a shard as it is. Only h5py
and numpy (Debian's python3-h5py); robomimic itself is not needed: the calls below are the ones
robomimic.utils.file_utils and robomimic.utils.dataset.SequenceDataset make.
"""
import argparse
import json
import sys

import h5py
import numpy as np


class Problem(Exception):
    pass


def expect(cond, what):
    if not cond:
        raise Problem(what)


def is_int(x):
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def check(path, want_demos, image_keys, image_size):
    with h5py.File(path, "r") as f:
        # file_utils.get_env_metadata_from_dataset: json.loads(f["data"].attrs["env_args"])
        expect("data" in f, "no group 'data'")
        env_args = f["data"].attrs["env_args"]
        expect(isinstance(env_args, str), f"data attr env_args is {type(env_args).__name__}, not str")
        env_meta = json.loads(env_args)
        for key, kind in (("env_name", str), ("env_kwargs", dict), ("type", int)):
            expect(key in env_meta, f"env_args lacks '{key}'")
            expect(isinstance(env_meta[key], kind), f"env_args['{key}'] is {type(env_meta[key]).__name__}")
        total = f["data"].attrs["total"]
        expect(is_int(total), f"data attr total is {type(total).__name__}, not an integer")

        # SequenceDataset.load_demo_info: demos sorted by their number
        demos = list(f["data"].keys())
        inds = np.argsort([int(elem[5:]) for elem in demos])
        demos = [demos[i] for i in inds]
        expect(demos == [f"demo_{i}" for i in range(len(demos))], f"demos are not demo_0..demo_n-1: {demos}")
        if want_demos is not None:
            expect(len(demos) == want_demos, f"{len(demos)} demos, expected {want_demos}")

        samples = 0
        obs_keys = ["state", "captions"] + image_keys
        for ep in demos:
            g = f[f"data/{ep}"]
            num_samples = g.attrs["num_samples"]
            expect(is_int(num_samples), f"{ep} attr num_samples is {type(num_samples).__name__}, not an integer")
            n = int(num_samples)
            expect(n >= 1, f"{ep} num_samples {n}")
            for key in ("task", "run"):
                expect(isinstance(g.attrs[key], str), f"{ep} attr {key} is {type(g.attrs[key]).__name__}, not str")
            for key in ("seed", "episode", "reward_step"):
                expect(is_int(g.attrs[key]), f"{ep} attr {key} is {type(g.attrs[key]).__name__}, not an integer")

            # SequenceDataset.load_dataset_in_memory / get_dataset_for_ep
            actions = g["actions"][()]
            expect(actions.shape == (n, 2) and actions.dtype == np.float32, f"{ep}/actions {actions.shape} {actions.dtype}")
            rewards = g["rewards"][()]
            expect(rewards.shape == (n,), f"{ep}/rewards {rewards.shape}")
            dones = g["dones"][()]
            expect(dones.shape == (n,) and dones[-1] == 1 and dones[:-1].sum() == 0, f"{ep}/dones {dones}")
            states = g["states"][()]
            expect(states.ndim == 2 and states.shape[0] == n and states.dtype == np.float64, f"{ep}/states {states.shape} {states.dtype}")
            expect(g["final_state"].shape == states.shape[1:], f"{ep}/final_state {g['final_state'].shape}")
            for key in obs_keys:
                obs = g[f"obs/{key}"][()]
                nxt = g[f"next_obs/{key}"][()]
                expect(obs.shape[0] == n and nxt.shape == obs.shape, f"{ep}/obs/{key} {obs.shape}, next_obs {nxt.shape}")
                expect(np.array_equal(nxt[:-1], obs[1:]), f"{ep}/next_obs/{key} is not obs shifted by one")
                if key.endswith("_image"):
                    expect(obs.dtype == np.uint8 and obs.shape[1:] == (image_size, image_size, 3), f"{ep}/obs/{key} {obs.shape} {obs.dtype}")
            samples += n
        expect(int(total) == samples, f"data attr total {total}, demos hold {samples}")
    return len(demos), samples


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("path")
    ap.add_argument("--demos", type=int)
    ap.add_argument("--image-keys", default="", help="comma-separated obs keys of images")
    ap.add_argument("--image-size", type=int, default=0)
    args = ap.parse_args()
    image_keys = [k for k in args.image_keys.split(",") if k]
    try:
        demos, samples = check(args.path, args.demos, image_keys, args.image_size)
    except (Problem, KeyError, ValueError, OSError) as e:
        print(f"robomimic_check: {args.path}: {e}", file=sys.stderr)
        return 1
    print(f"robomimic_check: {args.path}: ok ({demos} demos, {samples} samples)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
