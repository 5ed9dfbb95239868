// The sparseness meter: mean env steps a uniform random policy needs per success (the paper's
// definition), measured with parallel envs and an exact Poisson confidence interval.
#pragma once

#include <cstdint>
#include <functional>

#include "core/stats.h"
#include "core/task.h"
#include "env/stack_env.h"

namespace lcagent {

// What to measure.
struct SparsenessConfig {
  Task task;
  StackEnvConfig env;
  int64_t step_budget = 20000;  // env steps to spend (episodes are never cut short)
  int threads = 1;
  uint64_t seed = 0;
  double confidence = 0.95;
  // Called now and then from the measuring threads' coordinator with (steps, successes).
  std::function<void(int64_t, int64_t)> progress;
};

// What was measured. Episode k always uses reset seed s = DeriveSeed(seed, k) and action stream
// DeriveSeed(s, 1), and
// the result covers episodes 0..K-1 for the smallest K that spends the budget, so the figures do
// not depend on the thread count.
struct SparsenessResult {
  int64_t steps = 0;
  int64_t episodes = 0;
  int64_t successes = 0;
  double steps_per_success = 0;  // steps / successes; with no success, the lower bound below
  Interval interval;             // confidence interval of steps per success
  bool lower_bound_only = false; // no success: only `interval.low` (a one-sided bound) is known
  double seconds = 0;
  double env_steps_per_second = 0;
};

// Runs random-policy episodes until the budget is spent.
SparsenessResult MeasureSparseness(const SparsenessConfig& config);

// Samples a uniform random action of the workspace.
template <class Rng>
Action RandomAction(const StackEnvConfig& env, Rng& rng) {
  std::uniform_real_distribution<double> u(-env.workspace_half, env.workspace_half);
  const double x = u(rng);
  return {x, u(rng)};
}

}  // namespace lcagent
