#!/usr/bin/env python3
"""Runs a trained policy (the newest checkpoint of `lcagent train --out RUN`) greedily in the env.

    build/lcagent train --out runs/stack
    PYTHONPATH=build/python /usr/bin/python3 examples/python/run_policy.py runs/stack --episodes 20
"""

import argparse

import lcagent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a run directory (lcagent train --out)")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    policy = lcagent.Policy.load(args.run)
    env = lcagent.StackEnv(policy.task, cameras=False)
    print(f"{policy}: sub-goals {policy.subgoals}")
    solved = 0
    obs, _ = env.reset(seed=args.seed)
    for episode in range(args.episodes):
        picks = []
        while True:
            obs, reward, terminated, truncated, info = env.step(policy.act(obs))
            picks.append(info["primitive"])
            if terminated or truncated:
                break
        solved += int(terminated)
        print(f"episode {episode}: {'solved' if terminated else 'not solved'} after {len(picks)} steps ({', '.join(picks)})")
        obs, _ = env.reset()
    print(f"greedy success {solved}/{args.episodes}")


if __name__ == "__main__":
    main()
