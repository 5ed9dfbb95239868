#!/usr/bin/env bash
# Builds lcagent with sanitizers and runs its tests under them.
#
#   scripts/sanitize.sh              ASan + UBSan build (build-asan/), the whole suite
#   scripts/sanitize.sh --ci         the same build of the torch-free layers only (core, env, io,
#                                    store) and their fast tests: what CI runs, a few minutes
#   scripts/sanitize.sh --thread     ThreadSanitizer build (build-tsan/) of the threaded code, and
#                                    its tests: the thread pool, the collector's actors, the
#                                    actor/learner loop, the detector's batched scoring, the store
#   Any further arguments go to ctest (e.g. -R store -V).
#
# libtorch, OpenMP (libgomp), OpenBLAS and Mesa are Debian's uninstrumented builds: the
# suppression files in tests/sanitizers/ hide what is reported inside them and say why, line by
# line. A finding in lcagent's own code fails the run (halt_on_error; UBSan reports abort).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=address
if [[ "${1:-}" == "--ci" ]]; then mode=ci; shift; fi
if [[ "${1:-}" == "--thread" ]]; then mode=thread; shift; fi
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi

supp=$PWD/tests/sanitizers
jobs=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)
export EGL_PLATFORM=surfaceless OMP_NUM_THREADS=1
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="suppressions=$supp/ubsan.supp:print_stacktrace=1:halt_on_error=1"

case $mode in
  address|ci)
    dir=${LCAGENT_ASAN_DIR:-build-asan}
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLCAGENT_SANITIZE=ON -DLCAGENT_BENCH=OFF >/dev/null
    # detect_odr_violation=0: libtorch and its bundled protobuf define the same globals in several
    # of Debian's shared objects (not lcagent's to fix); new_delete_type_mismatch=0: libtorch frees
    # some objects through a base class without a virtual destructor (reported inside libtorch).
    export ASAN_OPTIONS="detect_leaks=1:detect_odr_violation=0:new_delete_type_mismatch=0:halt_on_error=1:abort_on_error=0"
    if [[ $mode == ci ]]; then
      cmake --build "$dir" -j"$jobs" --target test_core test_env test_io test_store
      exec ctest --test-dir "$dir" --output-on-failure -j"$jobs" --timeout 900 -L fast -R '^(core|env|io|store)[.]' "$@"
    fi
    cmake --build "$dir" -j"$jobs"
    exec ctest --test-dir "$dir" --output-on-failure -j"$jobs" --timeout 1800 "$@"
    ;;
  thread)
    dir=${LCAGENT_TSAN_DIR:-build-tsan}
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLCAGENT_TSAN=ON -DLCAGENT_BENCH=OFF >/dev/null
    cmake --build "$dir" -j"$jobs" --target test_core test_agent test_vlm test_store
    export TSAN_OPTIONS="suppressions=$supp/tsan.supp:halt_on_error=1:second_deadlock_stack=1:report_signal_unsafe=0"
    # The threaded tests, binary by binary (not ctest: its entries mix these with single-threaded cases).
    status=0
    run() {
      echo "== $1 $2"
      "$dir/$1" --gtest_filter="$2" --gtest_brief=1 || status=1
    }
    # CollectInferTest runs 2 actor threads; AsyncBc trains on the learner while they collect.
    run test_core 'ParallelTest.*:WorkerThreadsTest.*'
    run test_agent 'ThreadCollector.*:CollectInferTest.SameSeedSameCurveAndResumeContinuesIt:CollectInferTest.AsyncBcIsDeterministicAndLearns'
    run test_vlm 'DetectorTest.ConcurrentReadersGetTheSerialResults'
    run test_store 'LifelongStoreTest.SecondWriterIsRefusedNamingThePid:LifelongStoreTest.KillNineAtAnyMomentLosesNoReturnedShard'
    exit $status
    ;;
esac
