#include "core/progress.h"

#include <gtest/gtest.h>

namespace lcagent {
namespace {

TEST(ProgressTest, DurationText) {
  EXPECT_EQ(DurationText(0), "0s");
  EXPECT_EQ(DurationText(44.6), "45s");
  EXPECT_EQ(DurationText(192), "3m 12s");
  EXPECT_EQ(DurationText(2 * 3600 + 5 * 60 + 59), "2h 05m");
  EXPECT_EQ(DurationText(-3), "0s");
}

TEST(ProgressTest, EtaIsTheTimeLeftAtTheRateSoFar) {
  EXPECT_EQ(EtaText(0, 100, 10), "");      // nothing done yet: no rate
  EXPECT_EQ(EtaText(100, 100, 10), "");    // complete
  EXPECT_EQ(EtaText(25, 100, 10), "ETA 30s");
  EXPECT_EQ(EtaText(1000, 100000, 60), "ETA 1h 39m");
  EXPECT_EQ(EtaSuffix(25, 100, 10), " (ETA 30s)");
  EXPECT_EQ(EtaSuffix(100, 100, 10), "");
}

}  // namespace
}  // namespace lcagent
