#include "core/stats.h"

#include <gtest/gtest.h>

namespace lcagent {
namespace {

TEST(StatsTest, ChiSquareQuantilesMatchTables) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 2), 5.9915, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 10), 3.2470, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 1), 5.0239, 1e-3);
}

TEST(StatsTest, PoissonIntervalMatchesGarwood) {
  // 10 events in 1000 steps: rate CI [0.004795, 0.018390] (exact Garwood).
  const Interval i = PoissonRateInterval(10, 1000);
  EXPECT_NEAR(i.low, 0.004795, 1e-5);
  EXPECT_NEAR(i.high, 0.018390, 1e-5);
  // Zero events: the rule of three.
  EXPECT_NEAR(PoissonRateInterval(0, 1000).high, 0.0029957, 1e-6);
}

TEST(StatsTest, MeanStd) {
  const MeanStd m = ComputeMeanStd({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.std, 1.29099, 1e-5);
}

}  // namespace
}  // namespace lcagent
