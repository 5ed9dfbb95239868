#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds lcagent and runs the whole test suite (CTest),
# then the fast tests of the torch-free layers under ASan + UBSan (scripts/sanitize.sh --ci; the
# whole suite under the sanitizers is scripts/sanitize.sh). This is the README's test command and
# what CI runs. LCAGENT_SKIP_SANITIZE=1 leaves the sanitizer step out.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
BUILD=${LCAGENT_BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
# The core count is read without OMP_NUM_THREADS (exported below): GNU nproc honours that
# variable, and with it set to 1 the suite ran on one core.
JOBS=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)
cmake --build "$BUILD" -j"$JOBS"
export EGL_PLATFORM=surfaceless OMP_NUM_THREADS=1
ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout 600
if [[ "${LCAGENT_SKIP_SANITIZE:-0}" != 1 ]]; then
  ./scripts/sanitize.sh --ci
fi
