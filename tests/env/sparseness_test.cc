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

namespace lcagent {
namespace {

// Splitting through "grasping red" must agree with the order of the direct measurement of stacking
// (~10^3): a gross error (wrong weighting of the levels) would be off by orders of magnitude.
TEST(SplittingTest, StackEstimateHasTheDirectOrder) {
  SparsenessConfig cfg;
  cfg.task = StackTask(Color::kRed, Color::kBlue);
  cfg.threads = 2;
  SplittingConfig split;
  split.episodes = 150;
  split.continuations = 6;
  const SplittingResult r =
      EstimateSparsenessBySplitting(cfg, split, [](const WorldState& s) { return IsGrasping(s, Color::kRed); });
  EXPECT_GT(r.level1_hits, 10);
  EXPECT_GT(r.continuation_successes, 0);
  EXPECT_GT(r.steps_per_success, 200);
  EXPECT_LT(r.steps_per_success, 8000);
  EXPECT_LT(r.interval.low, r.steps_per_success);
  // Thread-count independent.
  cfg.threads = 1;
  split.episodes = 40;
  const SplittingResult one =
      EstimateSparsenessBySplitting(cfg, split, [](const WorldState& s) { return IsGrasping(s, Color::kRed); });
  cfg.threads = 2;
  const SplittingResult two =
      EstimateSparsenessBySplitting(cfg, split, [](const WorldState& s) { return IsGrasping(s, Color::kRed); });
  EXPECT_EQ(one.total_steps, two.total_steps);
  EXPECT_EQ(one.continuation_successes, two.continuation_successes);
}

}  // namespace
}  // namespace lcagent
