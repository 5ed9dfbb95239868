#include "env/env_throughput.h"

#include <gtest/gtest.h>

#include "core/task.h"

namespace lcagent {
namespace {

// Every thread does the whole workload, in episodes that end at the horizon and reset.
TEST(EnvThroughputTest, ParallelRenderedEnvsDoTheWholeWorkloadWithResets) {
  const StackEnv prototype({}, StackTask(Color::kRed, Color::kBlue));
  const EnvWorkload work{25, 7};
  const EnvThroughput r = RunRandomEnvs(prototype, 2, work, /*render=*/true);
  EXPECT_EQ(r.env_steps, 50);
  EXPECT_GE(r.resets, 2 * 3);  // horizon 10: at least 3 episodes a thread
  EXPECT_GT(r.physics_steps, r.env_steps);  // descents and settling are physics
  EXPECT_GT(r.seconds, 0.0);
}

// The recorded states are the workload's: as many physics states as a plain run of it steps (one
// more per teleport of the tool), one observation per reset and step, and the same again when
// recorded twice (the workload depends on its seed alone).
TEST(EnvThroughputTest, VisitedStatesAreTheWorkloadsOwn) {
  const StackEnv prototype({}, StackTask(Color::kRed, Color::kBlue));
  const EnvWorkload work{12, 3};
  const VisitedStates a = RecordVisitedStates(prototype, work, 1);
  const EnvThroughput plain = RunRandomEnvs(prototype, 1, work, false);
  EXPECT_EQ(a.env_steps, 12);
  EXPECT_EQ(a.physics_steps, plain.physics_steps);
  EXPECT_GE(static_cast<int64_t>(a.physics.size()), a.physics_steps);
  EXPECT_EQ(static_cast<int64_t>(a.observations.size()), 12 + plain.resets);
  const VisitedStates b = RecordVisitedStates(prototype, work, 1);
  EXPECT_EQ(a.physics, b.physics);
  EXPECT_EQ(a.observations, b.observations);
  const VisitedStates sparse = RecordVisitedStates(prototype, work, 10);
  EXPECT_LT(sparse.physics.size(), a.physics.size() / 5);
}

// The physics ceiling: thousands of raw mj_step calls a second even on a slow host (the scene
// measured 38k-77k steps/s here), rendering alone a positive rate, and testspeed's figure when
// Debian's binary is installed.
TEST(EnvThroughputTest, RawStepAndRenderingAloneTimeEveryState) {
  const StackEnv prototype({}, GraspTask(Color::kRed));
  const VisitedStates states = RecordVisitedStates(prototype, {5, 1}, 1);
  const TimedCalls raw = RawStepOnStates(prototype, states, 2);
  EXPECT_EQ(raw.count, 2 * static_cast<int64_t>(states.physics.size()));
  EXPECT_GT(raw.rate(), 1000.0);
  const TimedCalls render = RenderOnStates(prototype, states, 1);
  EXPECT_EQ(render.count, static_cast<int64_t>(states.observations.size()));
  EXPECT_GT(render.rate(), 0.0);
  EXPECT_EQ(TestspeedRate("/no/such/scene.xml"), -1.0);
}

}  // namespace
}  // namespace lcagent
