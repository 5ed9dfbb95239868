// The sparseness meter: mean env steps a uniform random policy needs per success (the paper's
// definition), measured with parallel envs and an exact Poisson confidence interval.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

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

// Settings of the two-level splitting estimate for tasks too sparse to measure directly.
struct SplittingConfig {
  int64_t episodes = 2000;   // level-1 random episodes
  int continuations = 20;    // random continuations from each state that first reaches level 1
};

// Result of the splitting estimate: p = P(reach level 1) * P(success | from the first level-1 state).
struct SplittingResult {
  int64_t episodes = 0;
  int64_t level1_hits = 0;        // episodes that reached level 1
  int64_t continuations = 0;
  int64_t continuation_successes = 0;
  int64_t total_steps = 0;        // env steps spent (both levels)
  double mean_episode_steps = 0;  // E[L] of plain random episodes
  double p_level1 = 0;
  double p_success_given_level1 = 0;
  double p_success = 0;           // per episode
  double steps_per_success = 0;   // E[L] / p
  Interval interval;              // ~95% (delta method on log p); infinite high end when p = 0
  double seconds = 0;
};

// Multilevel splitting for sparse tasks (used for Triple Stack with level 1 = "some object on top of
// another"): random episodes run to the horizon, and at the first step where `level1` holds the
// state is saved and `continuations` fresh random action streams continue from it. Deterministic in
// config.seed and independent of the thread count.
SplittingResult EstimateSparsenessBySplitting(const SparsenessConfig& config, const SplittingConfig& split,
                                              const std::function<bool(const WorldState&)>& level1);

// Level 1 for Triple Stack: some object rests on top of another.
bool AnyOnTop(const WorldState& s);

// The level 1 of the splitting estimate for one task: a state every success passes through.
struct SplittingLevel {
  std::function<bool(const WorldState&)> holds;  // true once an episode has reached the level
  std::string text;                              // what it is, for reports ("some object on top of another")
};

// The task's level 1, from its kind's row in env/kind_table.h; throws lcagent::Error naming the
// task when its kind has none (a grasp is measured directly).
SplittingLevel SplittingLevelFor(const Task& task);

// Samples a uniform random action of the workspace.
template <class Rng>
Action RandomAction(const StackEnvConfig& env, Rng& rng) {
  std::uniform_real_distribution<double> u(-env.workspace_half, env.workspace_half);
  const double x = u(rng);
  return {x, u(rng)};
}

}  // namespace lcagent
