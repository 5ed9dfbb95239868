#!/usr/bin/env bash
# Sets up a fresh machine, builds lcagent and runs the main job: the quick reproduction of the
# paper (`lcagent reproduce --quick`, about 7 minutes on 2 cores after the build): the tasks'
# sparseness; ours against the env-reward baseline on stack and Triple Stack with the pointer
# head (in minutes only this object-centric head learns; the paper's regime is --full); reuse of
# the lifelong store over three tasks; a new command scheduled with the shipped skills; a hand
# video imitated with them. It ends with the verdicts and where the report is:
# out/reproduce/report.html (one self-contained page) and report.md. Call it again to continue an
# interrupted run; arguments go to `lcagent reproduce` (e.g. --full, --only skills,imitation).
# This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
BUILD=${LCAGENT_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD" -j"$(env -u OMP_NUM_THREADS nproc)" --target lcagent
export EGL_PLATFORM=surfaceless
"$BUILD/lcagent" reproduce --out "${LCAGENT_REPORT:-out/reproduce}" "$@"
