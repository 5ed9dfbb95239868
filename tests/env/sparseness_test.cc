#include "env/sparseness.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace lcagent {
namespace {

TEST(SparsenessTest, GraspIsOrderTenAndIndependentOfThreads) {
  SparsenessConfig cfg;
  cfg.task = GraspTask(Color::kRed);
  cfg.step_budget = 1200;
  cfg.seed = 3;
  cfg.threads = 1;
  const SparsenessResult one = MeasureSparseness(cfg);
  cfg.threads = 2;
  const SparsenessResult two = MeasureSparseness(cfg);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.successes, two.successes);
  EXPECT_GE(one.steps, 1200);
  ASSERT_GT(one.successes, 0);
  // The paper: grasp sparseness ~10^1.
  EXPECT_GT(one.steps_per_success, 5);
  EXPECT_LT(one.steps_per_success, 60);
  EXPECT_LT(one.interval.low, one.steps_per_success);
  EXPECT_GT(one.interval.high, one.steps_per_success);
}

TEST(SparsenessTest, NoSuccessGivesALowerBound) {
  SparsenessConfig cfg;
  cfg.task = TripleStackTask();
  cfg.step_budget = 100;
  const SparsenessResult r = MeasureSparseness(cfg);
  EXPECT_EQ(r.successes, 0);
  EXPECT_TRUE(r.lower_bound_only);
  EXPECT_NEAR(r.steps_per_success, r.steps / 2.9957, 1.0) << "rule of three";
  EXPECT_TRUE(std::isinf(r.interval.high));
}

TEST(SparsenessTest, BadBudgetIsAnError) {
  SparsenessConfig cfg;
  cfg.task = TripleStackTask();
  cfg.step_budget = 0;
  EXPECT_THROW(MeasureSparseness(cfg), Error);
}

}  // namespace
}  // namespace lcagent
