#!/usr/bin/env python3
"""Carries out a new command with learned skills (the scheduler), and prints what each episode did.

    build/lcagent train-skills --out out/skills0 --steps 20000
    PYTHONPATH=build/python /usr/bin/python3 examples/python/run_skills.py out/skills0 "Stack all three objects"
"""

import argparse

import lcagent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("skills", help="a skills directory (lcagent train-skills --out)")
    parser.add_argument("command", nargs="?", default="Stack all three objects")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--recover", action="store_true", help="the closed-loop scheduler")
    args = parser.parse_args()

    skills = lcagent.Skills(args.skills)
    print(f"{skills}; plan of {args.command!r}: {lcagent.plan(args.command)['subgoals']}")
    result = skills.run(args.command, episodes=args.episodes, recover=args.recover, steps=True)
    for k, episode in enumerate(result["episode_log"]):
        skills_used = [s["skill"] for s in episode["steps"]]
        print(f"episode {k}: {'solved' if episode['solved'] else 'failed: ' + episode['failure']} "
              f"in {len(skills_used)} steps; final: {episode['final_captions']}")
    print(f"success {result['success']:.2f} over {result['episodes']} episodes ({result['mode']})")


if __name__ == "__main__":
    main()
