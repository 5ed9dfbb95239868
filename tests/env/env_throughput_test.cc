#include "env/env_throughput.h"

#include <gtest/gtest.h>

#include "core/task.h"

namespace lcagent {
namespace {

// The clock starts only once every env and renderer exists, so even a short budget is spent
// stepping rather than setting up EGL.
TEST(EnvThroughputTest, ParallelRenderedEnvsStepWithinTheBudget) {
  const StackEnv prototype({}, StackTask(Color::kRed, Color::kBlue));
  const EnvThroughput r = RunRandomEnvs(prototype, 2, 0.3, /*render=*/true, 7);
  EXPECT_GT(r.env_steps, 0);
  EXPECT_GT(r.physics_steps, r.env_steps);  // descents and settling are physics
  EXPECT_GE(r.seconds, 0.3);
  EXPECT_GT(r.env_rate(), 0.0);
}

TEST(EnvThroughputTest, ZeroBudgetTakesNoStep) {
  const StackEnv prototype({}, GraspTask(Color::kRed));
  const EnvThroughput r = RunRandomEnvs(prototype, 1, 0.0, /*render=*/false, 7);
  EXPECT_EQ(r.env_steps, 0);
}

}  // namespace
}  // namespace lcagent
