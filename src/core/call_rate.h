// How fast a call runs: repeated for a wall-clock budget, reported per call. For benchmarks only
// (`lcagent bench ...`); tests never assert times.
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>

namespace lcagent {

struct CallRate {
  double calls_per_s = 0;     // wall clock
  double cpu_s_per_call = 0;  // CPU time of the calling thread
};

// Calls `f` `warmup` times untimed, then until `seconds` of wall clock have passed (at least once).
template <typename F>
CallRate MeasureCallRate(double seconds, int warmup, F&& f) {
  auto thread_cpu_s = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
  };
  for (int i = 0; i < warmup; ++i) f();
  int64_t calls = 0;
  const double cpu0 = thread_cpu_s();
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  do {
    f();
    ++calls;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (elapsed < seconds);
  return {double(calls) / elapsed, (thread_cpu_s() - cpu0) / double(calls)};
}

}  // namespace lcagent
