#!/usr/bin/env python3
"""Reads a lifelong store as a dataset: episodes per task and what their rewards were, then replays
one stored episode in the env rebuilt from the store's env_args.

    build/lcagent train --store out/store --out runs/stack
    PYTHONPATH=build/python /usr/bin/python3 examples/python/read_store.py out/store
"""

import argparse
import collections

import numpy as np

import lcagent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", help="a lifelong store directory (lcagent train --store)")
    args = parser.parse_args()

    store = lcagent.Store(args.store)
    print(store)
    per_task = collections.Counter()
    rewarded = collections.Counter()
    first = None
    for demo in store:
        first = first or demo
        per_task[demo["attrs"]["task"]] += 1
        rewarded[demo["attrs"]["task"]] += int(demo["rewards"].sum() > 0)
    for task, n in per_task.items():
        print(f"{task}: {n} episodes, {rewarded[task]} rewarded by the env")
    if first is None:
        return
    env = store.env(first["attrs"]["task"], cameras=False)
    obs, _ = env.reset(options={"episode_seed": first["attrs"]["seed"]})
    for action in first["actions"]:
        obs, reward, terminated, truncated, info = env.step(action)
    same = np.allclose(obs["state"], first["next_obs"]["state"][-1], atol=1e-6)
    print(f"replayed the first episode ({len(first['actions'])} actions): "
          f"{'the same final state as stored' if same else 'a different final state'}")


if __name__ == "__main__":
    main()
