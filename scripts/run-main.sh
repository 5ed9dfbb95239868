#!/usr/bin/env bash
# Sets up a fresh machine, builds lcagent and runs the main job on the embedded defaults:
# builds the scene, runs one random episode (PNG frames + MP4 in out/episode/) and measures the
# grasp task's sparseness. This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
BUILD=${LCAGENT_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD" -j"$(nproc)" --target lcagent
export EGL_PLATFORM=surfaceless
"$BUILD/lcagent" episode --out out/episode "$@"
