// A task run (`lcagent train`): the Collect & Infer round loop (round_loop.h) on one goal, the
// task's, in a run directory (core/run_directory.h). The planner's sub-goals are the captions the
// rewards detect; the goal is the normalised mean of their text embeddings.
//
// Run directory: the common layout (core/run_directory.h) and
//   plan.json            the planner's sub-goals
//   checkpoints/round_NNNNNN/{trainer.safetensors, buffer.safetensors, state.json}
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "agent/agent_config.h"
#include "agent/collector.h"
#include "agent/extraction.h"
#include "agent/round_metrics.h"
#include "agent/subgoal_rewards.h"
#include "policy/action_grid.h"

namespace lcagent::agent {

class RoundLoop;

// A run in its directory.
class CollectInferRun {
 public:
  // Starts a run in `dir`, which must not exist or be empty (throws lcagent::Error otherwise, never
  // overwriting). Plans the task first: a refused task leaves no directory behind.
  static std::unique_ptr<CollectInferRun> Create(const AgentConfig& config, const std::string& dir,
                                                 CollectorFactory factory = nullptr);
  // Continues a run from its newest checkpoint (config.json is the run's; `max_env_steps` > 0
  // extends or shortens the budget). Throws lcagent::Error naming what is missing or corrupt.
  static std::unique_ptr<CollectInferRun> Resume(const std::string& dir, int64_t max_env_steps = 0,
                                                 CollectorFactory factory = nullptr);
  // Opens a run's newest checkpoint for inspection (Rollouts) without writing anything, so it is
  // safe on a run that is still training; Step throws on a run opened this way. `horizon` > 0
  // replaces the env's episode step limit for the rollouts (e.g. to match the scheduler's budget).
  // `dir` "" is the shipped stack policy (assets/models/policy_stack; `dir()` says where).
  static std::unique_ptr<CollectInferRun> Open(const std::string& dir, int horizon = 0);
  ~CollectInferRun();

  // Runs one round (the first call of a new run evaluates the untrained policy: round 0) and
  // persists it. Returns its metrics.
  RoundMetrics Step();
  // True when the env-step budget is spent or the target success rate was reached.
  bool Finished() const;
  // `episodes` episodes of the current policy on the run's task (seeds DeriveSeed(stream_seed, k)),
  // sampled by `act`, without rendering: for inspecting what the policy does (lcagent eval).
  std::vector<Episode> Rollouts(const policy::ActConfig& act, uint64_t stream_seed, int episodes);
  // The current policy as a frozen snapshot, the run's goal vector (what the policy is conditioned
  // on) and the action grid its cells lie on: to act outside the loop (the Python module's Policy).
  std::unique_ptr<policy::PolicyActor> Snapshot() const;
  const std::vector<float>& goal() const;
  policy::ActionGrid grid() const;
  // The rows so far (from metrics.csv on resume, then appended).
  const std::vector<RoundMetrics>& history() const;
  // Sub-goal rewards given so far, per sub-goal caption text.
  const std::map<std::string, int64_t>& rewards_per_subgoal() const;
  // The plan's sub-goals.
  const SubgoalSet& subgoals() const;
  const AgentConfig& config() const;
  const std::string& dir() const;
  // Seconds of this process's rounds (excludes earlier sessions of a resumed run).
  double session_seconds() const;
  // What round 0 extracted from the store (all zero without a store, reuse or stored episodes).
  const ExtractionStats& extraction() const;

 private:
  CollectInferRun() = default;
  static std::unique_ptr<CollectInferRun> Build(AgentConfig config, const std::string& dir, std::string run_id,
                                                CollectorFactory factory, bool read_only);

  std::unique_ptr<RoundLoop> loop_;
};

}  // namespace lcagent::agent
