#!/bin/sh
# The environment every test process runs in (CMakeLists.txt starts each test binary through this
# script): headless EGL, and one OpenMP thread per test process, so that ctest -j fills the cores
# with processes instead of each process starting threads for all of them.
export EGL_PLATFORM=surfaceless OMP_NUM_THREADS=1
exec "$@"
