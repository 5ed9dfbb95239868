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

// The physics ceiling: thousands of raw mj_step calls a second even on a slow host (the scene
// measured 38k-77k steps/s here), and testspeed's figure when Debian's binary is installed.
TEST(EnvThroughputTest, RawStepRateIsMuJoCosOwn) {
  const StackEnv prototype({}, GraspTask(Color::kRed));
  EXPECT_GT(RawStepRate(prototype, 0.05), 1000.0);
  EXPECT_EQ(TestspeedRate("/no/such/scene.xml"), -1.0);
}

}  // namespace
}  // namespace lcagent
