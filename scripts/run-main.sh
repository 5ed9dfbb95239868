#!/usr/bin/env bash
# Sets up a fresh machine, builds lcagent and runs the main job on the embedded defaults: one
# random episode rendered (PNG frames + MP4 in out/episode/), then a short Collect & Infer run of
# the agent on "Stack the red object on the blue object" with the embedded VLM's sub-goal rewards
# (3,000 env steps, about a minute) in a new directory out/main/run-<time>/ (config, metrics.csv,
# policy, checkpoints), `lcagent eval` of the result, and its learning curve
# (RUN/learning_curve.png, scripts/plot_run.py). This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
BUILD=${LCAGENT_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD" -j"$(nproc)" --target lcagent
export EGL_PLATFORM=surfaceless
"$BUILD/lcagent" episode --out out/episode
RUN="out/main/run-$(date +%Y%m%d-%H%M%S)"
"$BUILD/lcagent" train --task "Stack the red object on the blue object" --steps 3000 --out "$RUN" "$@"
"$BUILD/lcagent" eval "$RUN" --episodes 50   # what the trained policy does
source scripts/lib.sh                          # PY: Debian's python3 with matplotlib
"$PY" scripts/plot_run.py "$RUN"               # the learning curve: RUN/learning_curve.png
