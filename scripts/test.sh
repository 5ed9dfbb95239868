#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds lcagent and runs the whole test suite (CTest).
# This is the README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
BUILD=${LCAGENT_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD" -j"$(nproc)"
export EGL_PLATFORM=surfaceless OMP_NUM_THREADS=1
ctest --test-dir "$BUILD" --output-on-failure -j"$(nproc)" --timeout 600
