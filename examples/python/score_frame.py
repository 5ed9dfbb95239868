#!/usr/bin/env python3
"""Scores one camera observation against every caption with the VLM, next to what the annotator says.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/score_frame.py --seed 2
"""

import argparse

import lcagent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--vlm", default="", help="VLM directory (default: the embedded model)")
    args = parser.parse_args()

    env = lcagent.StackEnv("Stack the red object on the blue object")
    detector = lcagent.Detector(args.vlm)
    obs, _ = env.reset(seed=args.seed)
    # An expert's two steps, read from the state vector: pick red where it lies, place it on blue.
    env.step(obs["state"][0:2])
    obs, reward, terminated, truncated, info = env.step(obs["state"][6:8])
    print(f"after picking red and placing it on blue: reward {reward}, terminated {terminated}")
    scores = detector.scores(obs, lcagent.all_captions)[0]
    print(f"{'VLM score':>9}  {'VLM':>4}  {'true':>4}  caption (gamma {detector.gamma})")
    for score, caption in sorted(zip(scores, lcagent.all_captions), reverse=True):
        print(f"{score:9.3f}  {'yes' if score > detector.gamma else '':>4}  "
              f"{'yes' if caption in info['captions'] else '':>4}  {caption}")


if __name__ == "__main__":
    main()
