// The Collect & Infer loop (paper, section 4 and Algorithm 1, training time), one run directory.
//
// Round r:
//   Collect  N episodes with a frozen snapshot of the policy, conditioned on the task's goal
//            embedding, sampling with temperature + epsilon (EpisodeCollector).
//   Infer    per episode (infer_rewards.h): sub-goal detections (VLM cosine > gamma, or the annotator for the oracle)
//            and the env reward -> rewarded prefixes (relabel.h) -> the task buffer, conditioned
//            on the task (samples weighted prefix_decay^(steps before the reward), each reward
//            source its own share with balance_rewards); then `bc_steps` BC minibatches on the
//            whole buffer, or, with async_bc, during the next Collect (actors one round behind).
//   Evaluate greedy episodes on fixed held-out seeds; the ground-truth precision of the sub-goal
//            rewards given so far.
//   Persist  one metrics.csv row, then a checkpoint (policy + Adam + buffer + counters).
//
// Run directory:
//   config.json          AgentConfig (the seed included), written once
//   plan.json            the planner's sub-goals
//   metrics.csv          one row per round (round 0: the untrained policy)
//   policy.safetensors   the latest policy (weights + config)
//   checkpoints/LATEST   name of the newest complete checkpoint directory (replaced atomically)
//   checkpoints/round_NNNNNN/{trainer.safetensors, buffer.safetensors, state.json}
//   run_id               the id its episodes carry in the lifelong store
//   extraction.json      with a store and reuse: what round 0 extracted from it (extraction.h)
// With a store (config.store), every round's episodes are appended to it as one shard keyed by the
// run id and the round (a resumed run re-collects a lost round identically, and the store keeps
// one copy), and a new run extracts from it first: the prefixes its sub-goals and its task's
// predicate find go into the buffer, BC runs reuse_bc_steps on them, and round 0 evaluates that.
// All randomness derives from the seed and counters kept in state.json (episode k of the training
// stream, BC batches of round r), so a resumed run continues the same curve; a kill loses at most
// the round in flight (metrics rows after the checkpoint are dropped on resume).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "agent/agent_config.h"
#include "agent/collector.h"
#include "agent/extraction.h"
#include "agent/subgoal_rewards.h"
#include "agent/task_buffer.h"
#include "env/stack_env.h"
#include "policy/bc_trainer.h"

namespace lcagent::vlm {
class Detector;
}
namespace lcagent::store {
class LifelongStore;
}

namespace lcagent::agent {

// One metrics.csv row.
struct RoundMetrics {
  int round = 0;
  int64_t env_steps = 0;             // training env steps so far (the x-axis)
  int64_t episodes = 0;              // training episodes so far
  int64_t buffer_samples = 0;
  int64_t buffer_prefixes = 0;
  int64_t env_rewards = 0;           // training episodes the env rewarded, so far
  int64_t subgoal_rewards = 0;       // sub-goal rewards given (first detections), so far
  int64_t subgoal_rewards_true = 0;  // ... of which the annotator agrees at that observation
  int64_t subgoal_missed = 0;        // sub-goal first occurrences (annotator) that earned no reward
  double reward_precision = 0;       // subgoal_rewards_true / subgoal_rewards (NaN when none)
  double eval_success = 0;           // greedy success rate on the evaluation seeds
  double bc_loss = 0;                // mean BC loss of the round (NaN when no BC ran)
  double collect_s = 0, infer_s = 0, bc_s = 0, eval_s = 0;  // this round's phases
  double wall_s = 0;                 // run time so far (all rounds, across resumes)
  double busy_s = 0;                 // this round's loop time: collect + infer + bc (async: collect||bc + infer)
  double steps_per_s = 0;            // this round's env steps / busy_s
  CollectStats collect;              // where the collect time went (not in the CSV)
};

// metrics.csv's header line (no newline) and a row in its format.
std::string MetricsCsvHeader();
std::string MetricsCsvRow(const RoundMetrics& m);

// Builds the collector of a run; the default is a ThreadCollector with config.actors threads.
using CollectorFactory = std::function<std::unique_ptr<EpisodeCollector>(
    const mjModel* scene, const AgentConfig& config, std::shared_ptr<const vlm::Detector> detector)>;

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
  // The rows so far (from metrics.csv on resume, then appended).
  const std::vector<RoundMetrics>& history() const { return history_; }
  // Sub-goal rewards given so far, per sub-goal caption text.
  const std::map<std::string, int64_t>& rewards_per_subgoal() const { return per_subgoal_; }
  // The plan's sub-goals.
  const SubgoalSet& subgoals() const { return subgoals_; }
  const AgentConfig& config() const { return config_; }
  const std::string& dir() const { return dir_; }
  // Seconds of this process's rounds (excludes earlier sessions of a resumed run).
  double session_seconds() const { return session_s_; }
  // What round 0 extracted from the store (all zero without a store, reuse or stored episodes).
  const ExtractionStats& extraction() const { return extraction_; }

 private:
  CollectInferRun(AgentConfig config, std::string dir, CollectorFactory factory);
  void Init();
  RoundMetrics Evaluate(RoundMetrics m);
  // `steps` minibatches (default bc_steps) of round `round` on the buffer; the mean loss (NaN when none ran).
  double RunBc(int round, int steps = -1);
  // Adds an Infer outcome's prefixes to the buffer (the online rounds and the extraction alike).
  void AddPrefixes(const std::vector<Episode>& episodes, const InferOutcome& outcome);
  // Round 0 with a store: extraction, then reuse_bc_steps of BC on what it found.
  void ExtractAndTransfer(RoundMetrics& m);
  // Appends a round's episodes to the store (a no-op for a round stored before).
  void AppendToStore(const std::vector<Episode>& episodes, int round);
  void Persist(const RoundMetrics& m);
  void LoadCheckpoint();
  static std::unique_ptr<CollectInferRun> Load(const std::string& dir, int64_t max_env_steps, CollectorFactory factory,
                                               bool read_only, int horizon = 0);

  AgentConfig config_;
  std::string dir_;
  CollectorFactory factory_;
  std::unique_ptr<StackEnv> prototype_;  // owns the compiled scene the actors copy
  std::shared_ptr<const vlm::Detector> detector_;
  SubgoalSet subgoals_;
  std::vector<float> goal_;
  int goal_id_ = 0;
  std::unique_ptr<policy::BcTrainer> trainer_;
  std::unique_ptr<TaskBuffer> buffer_;
  std::unique_ptr<EpisodeCollector> collector_;
  std::vector<RoundMetrics> history_;
  std::map<std::string, int64_t> per_subgoal_;
  RoundMetrics totals_;  // counters carried from round to round
  double session_s_ = 0;
  bool read_only_ = false;
  std::unique_ptr<store::LifelongStore> store_;
  std::string run_id_, vlm_sha256_;
  ExtractionStats extraction_;
};

}  // namespace lcagent::agent
