#include "core/call_rate.h"

#include <gtest/gtest.h>

namespace lcagent {
namespace {

// A zero budget times exactly one call after the warm-up ones; the rates are finite and positive.
TEST(CallRateTest, ZeroBudgetTimesOneCallAfterTheWarmUp) {
  int calls = 0;
  const CallRate r = MeasureCallRate(0.0, 3, [&] { ++calls; });
  EXPECT_EQ(calls, 4);
  EXPECT_GT(r.calls_per_s, 0.0);
  EXPECT_GE(r.cpu_s_per_call, 0.0);
}

// Work done on the calling thread shows up as its CPU time per call.
TEST(CallRateTest, CountsTheCallingThreadsCpuTime) {
  volatile double sink = 0;
  const CallRate r = MeasureCallRate(0.0, 0, [&] {
    for (int i = 0; i < 20000000; ++i) sink = sink + 1e-9 * i;
  });
  EXPECT_GT(r.cpu_s_per_call, 0.0);
  EXPECT_LE(r.cpu_s_per_call, 1.5 / r.calls_per_s + 1e-3);  // CPU time of one thread cannot exceed its wall time much
}

}  // namespace
}  // namespace lcagent
