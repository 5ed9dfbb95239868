#!/usr/bin/env python3
"""A random policy in lcagent's stacking env, with Gymnasium's loop. Prints what each episode did.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/random_policy.py --episodes 5
"""

import argparse

import lcagent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="Stack the red object on the blue object")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cameras", action="store_true", help="observe the two camera views too (slower)")
    args = parser.parse_args()

    env = lcagent.StackEnv(args.task, cameras=args.cameras)
    env.action_space.seed(args.seed)
    obs, info = env.reset(seed=args.seed)
    print(f"task: {info['task']}; plan: {lcagent.plan(info['task'])['subgoals']}")
    solved = 0
    for episode in range(args.episodes):
        steps, seen = 0, set()
        while True:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            steps += 1
            seen.update(info["captions"])
            if terminated or truncated:
                break
        solved += int(terminated)
        print(f"episode {episode}: {steps} steps, {'solved' if terminated else 'not solved'}; "
              f"captions seen: {sorted(seen) or 'none'}")
        obs, info = env.reset()
    print(f"{solved}/{args.episodes} episodes solved by chance")


if __name__ == "__main__":
    main()
