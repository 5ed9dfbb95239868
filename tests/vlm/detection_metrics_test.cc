#include "vlm/detection_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "error_of.h"

namespace lcagent::vlm {
namespace {

TEST(DetectionMetricsTest, PrecisionAndRecallWithTheirEmptyCases) {
  EXPECT_DOUBLE_EQ(PrecisionOf(3, 1), 0.75);
  EXPECT_DOUBLE_EQ(RecallOf(3, 3), 0.5);
  EXPECT_DOUBLE_EQ(PrecisionOf(0, 0), 1.0);  // nothing predicted positive
  EXPECT_DOUBLE_EQ(RecallOf(0, 0), 1.0);     // no positives
  DetectionMetrics m;
  m.tp = 8, m.fp = 2, m.fn = 8;
  EXPECT_DOUBLE_EQ(m.Precision(), 0.8);
  EXPECT_DOUBLE_EQ(m.Recall(), 0.5);
}

TEST(DetectionMetricsTest, PerCaptionJsonHasCountsAndRates) {
  DetectionMetrics m;
  m.per_caption = {{1, 1, 0, 5}, {0, 0, 2, 3}};
  const nlohmann::json j = PerCaptionJson(m, {"a", "b"});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].at("caption"), "a");
  EXPECT_EQ(j[0].at("tn"), 5);
  EXPECT_DOUBLE_EQ(j[0].at("precision").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j[1].at("precision").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j[1].at("recall").get<double>(), 0.0);
  EXPECT_THAT(lcagent::testing::ErrorOf([&] { PerCaptionJson(m, {"a"}); }),
              ::testing::HasSubstr("2 per-caption rows for 1 captions"));
}

}  // namespace
}  // namespace lcagent::vlm
