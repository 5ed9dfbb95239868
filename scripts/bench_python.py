#!/usr/bin/env python3
"""Speed of lcagent from Python against the same work in C++ (docs/python.md).

Env steps/s of uniform random actions in episodes reset at their end, with and without the two
camera views in every observation, on 1 thread and on 2 Python threads stepping 2 envs; next to
`lcagent bench env`'s figures for the same loop in C++. Then the VLM: images/s of
Detector.embed_images at batch 1 and 64 from Python next to `lcagent bench vlm` in C++ on the
embedded model. Run it on an idle machine:

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python.py [--steps 500] [--repeats 5]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time

import numpy as np

import lcagent


def steps_per_second(envs, steps, seed):
    """Every env takes `steps` random steps on its own thread; returns the summed env steps/s."""
    barrier = threading.Barrier(len(envs) + 1)

    def work(env, k):
        rng = np.random.default_rng(seed + k)
        h = env.action_space.high[0]
        env.reset(seed=seed + k)
        barrier.wait()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(rng.uniform(-h, h, 2))
            if terminated or truncated:
                env.reset()
        barrier.wait()

    threads = [threading.Thread(target=work, args=(e, k)) for k, e in enumerate(envs)]
    for t in threads:
        t.start()
    barrier.wait()
    start = time.perf_counter()
    barrier.wait()
    seconds = time.perf_counter() - start
    for t in threads:
        t.join()
    return len(envs) * steps / seconds


def median_rate(envs, steps, repeats, seed):
    steps_per_second(envs, max(20, steps // 10), seed)  # warm-up
    return statistics.median(steps_per_second(envs, steps, seed + 100 * r) for r in range(repeats))


def embed_rate(detector, batch, seconds):
    images = np.random.default_rng(0).integers(0, 256, (batch, 2, 128, 128, 3), dtype=np.uint8)
    detector.embed_images(images)  # warm-up
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        detector.embed_images(images)
        calls += 1
    return calls * batch / (time.perf_counter() - start)


def lcagent_json(binary, args):
    env = dict(os.environ, EGL_PLATFORM=os.environ.get("EGL_PLATFORM", "surfaceless"))
    out = subprocess.run([binary, *args, "--json"], check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500, help="env steps per env in every measurement")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=2.0, help="seconds per VLM measurement")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--lcagent", default=os.path.join(os.path.dirname(__file__), "..", "build", "lcagent"))
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    args = parser.parse_args()

    figures = {"env": {}, "vlm": {}}
    cpp = lcagent_json(args.lcagent, ["bench", "env", "--steps", str(args.steps), "--repeats", str(args.repeats),
                                      "--threads", "2", "--seed", str(args.seed)])
    for mode, cameras in (("no_render", False), ("rendered", True)):
        envs = [lcagent.StackEnv(cameras=cameras) for _ in range(2)]
        one = median_rate(envs[:1], args.steps, args.repeats, args.seed)
        two = median_rate(envs, args.steps, args.repeats, args.seed)
        c = cpp[f"env_steps_per_s_{mode}"]
        figures["env"][mode] = {"python_1_thread": one, "python_2_threads": two,
                                "cpp_1_thread": c["1_thread"]["median"], "cpp_2_threads": c["n_threads"]["median"]}
    detector = lcagent.Detector()
    model = os.path.join(os.path.dirname(lcagent.__file__), "..", "..", "..", "assets", "models", "vlm")
    for batch in (1, 64):
        c = lcagent_json(args.lcagent, ["bench", "vlm", "--model", model, "--batch", str(batch),
                                        "--seconds", str(args.seconds)])
        figures["vlm"][f"batch_{batch}"] = {"python_images_per_s": embed_rate(detector, batch, args.seconds),
                                            "cpp": c}
    if args.json:
        json.dump(figures, sys.stdout, indent=1)
        print()
        return
    print(f"{'env steps/s':<22} {'C++ 1 thr':>10} {'Python':>10} {'C++/Py':>7}   "
          f"{'C++ 2 thr':>10} {'Python':>10} {'C++/Py':>7}   {'Py 2/1':>6}")
    for mode, f in figures["env"].items():
        print(f"{mode:<22} {f['cpp_1_thread']:>10.0f} {f['python_1_thread']:>10.0f} "
              f"{f['cpp_1_thread'] / f['python_1_thread']:>7.3f}   {f['cpp_2_threads']:>10.0f} "
              f"{f['python_2_threads']:>10.0f} {f['cpp_2_threads'] / f['python_2_threads']:>7.3f}   "
              f"{f['python_2_threads'] / f['python_1_thread']:>6.2f}")
    print(f"{'VLM observations/s':<22} {'C++':>10} {'Python':>10} {'C++/Py':>7}")
    for name, f in figures["vlm"].items():
        cpp_rate = f["cpp"]["images_per_s_batch1" if name == "batch_1" else "images_per_s_batch"]
        f["cpp_images_per_s"] = cpp_rate
        print(f"{'embed, ' + name.replace('_', ' '):<22} {cpp_rate:>10.0f} {f['python_images_per_s']:>10.0f} "
              f"{cpp_rate / f['python_images_per_s']:>7.3f}")


if __name__ == "__main__":
    main()
