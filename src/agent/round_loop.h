// The Collect & Infer round loop (paper, section 4 and Algorithm 1, training time) over a set of
// goals, in a run directory: a task run is one goal (agent/collect_infer.h), a skill run one goal
// per skill (skills/skill_run.h). Both are this loop with another GoalSet.
//
// Round r:
//   Collect  N episodes with a frozen snapshot of the policy, sampling with temperature +
//            epsilon; with several goals each episode's goal is drawn in proportion to 1.1 - the
//            goal's last greedy success (the weak goals get the episodes), and goal g's episodes
//            are the next ones of its own stream, so what episode k of goal g does depends only on
//            the policy and k.
//   Infer    per goal's episodes (infer_rewards.h): sub-goal detections (VLM cosine > gamma, or
//            the annotator for the oracle) and the env reward -> rewarded prefixes (relabel.h) ->
//            the task buffer; each prefix conditioned on the episode's goal with its reward source
//            kept (a task run: each source its own share with balance_rewards), or, when the
//            captions are the goals, on the goal of the caption detected (hindsight relabeling in
//            language). Then BC minibatches on the whole buffer, or, with async_bc, during the
//            next Collect (actors one round behind). With a reset schedule, whenever the buffer
//            has grown by its factor the policy is re-initialised and trained on the whole buffer.
//   Evaluate per goal, greedy episodes on fixed held-out seeds; the ground-truth precision of the
//            sub-goal rewards given so far.
//   Persist  one metrics.csv row, then a checkpoint (policy + Adam + buffer + counters).
// With a store (config.store), every round's episodes are appended to it, one shard per goal keyed
// by the run id, the round and the goal (a resumed run re-collects a lost round identically, and
// the store keeps one copy), and a new run extracts from it first: the prefixes its captions (and,
// for a task run, its task's predicate) find go into the buffer, BC runs reuse_bc_steps on them,
// and round 0 evaluates that. All randomness derives from the seed and counters kept in
// state.json (episode k of goal g's stream, BC batches of round r), so a resumed run continues the
// same curve; a kill loses at most the round in flight (metrics rows after the checkpoint are
// dropped on resume).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "agent/agent_config.h"
#include "agent/collector.h"
#include "agent/extraction.h"
#include "agent/infer_rewards.h"
#include "agent/round_metrics.h"
#include "agent/subgoal_rewards.h"
#include "agent/task_buffer.h"
#include "core/run_directory.h"
#include "env/stack_env.h"
#include "policy/action_grid.h"
#include "policy/bc_trainer.h"

namespace lcagent::vlm {
class Detector;
}
namespace lcagent::store {
class LifelongStore;
}

namespace lcagent::agent {

// One goal of a run: what the policy is conditioned on and what ends and scores its episodes.
struct RunGoal {
  Task task;                       // its success ends and scores the goal's episodes
  std::vector<float> embedding;    // the policy's goal vector
  std::string store_task;          // the task text its episodes carry in the store
  std::string slug;                // skill runs: the success_<slug> column and the shard suffix; "" for a task run
};

// What a run learns and how its rewards become samples.
struct GoalSet {
  std::vector<RunGoal> goals;
  SubgoalSet detect;               // the captions whose first detections are rewards
  InferSettings infer;
  // false (a task run): every prefix is a sample of the episode's goal, its reward source kept.
  // true (skills): caption g is goal g: a detection of it rewards goal g, the env reward the
  // episode's own goal, and the extraction keeps the detections only (a stored episode's env
  // reward belongs to another task).
  bool captions_are_goals = false;
  // false (one goal): its episodes are the training stream itself; true: goal g has stream g of it.
  bool per_goal_streams = false;
  double env_reward_share = 0;     // TaskBuffer::Sample
  // Re-initialisation of the policy (SkillsConfig): first at reset_samples buffer samples (0:
  // never), then whenever the buffer has grown by reset_growth; reset_bc_steps of BC after each.
  int64_t reset_samples = 0;
  double reset_growth = 1.5;
  int reset_bc_steps = 0;
};

// The settings checks every run makes before anything is written (throws lcagent::Error).
void CheckLoopConfig(const AgentConfig& config);
// The run's VLM (ResolvedVlmDir), or an error that says how to pass one.
std::shared_ptr<const vlm::Detector> LoadRunDetector(const AgentConfig& config);
// The detector's L2-normalised text embedding of each caption; throws lcagent::Error naming
// `vlm_dir` when its size is not the policy's `goal_dim`.
std::vector<std::vector<float>> EmbedCaptions(const vlm::Detector& detector, const std::vector<Caption>& captions,
                                              int goal_dim, const std::string& vlm_dir);

class RoundLoop {
 public:
  // Builds the env, policy, buffer, collector and (unless read-only) the store of a run; writes
  // nothing. `config.policy.workspace_half` is set to the env's.
  RoundLoop(AgentConfig config, GoalSet goals, std::shared_ptr<const vlm::Detector> detector, RunDirectory dir,
            std::string run_id, CollectorFactory factory, bool read_only);
  ~RoundLoop();

  // Continues from the newest checkpoint (or starts metrics.csv again when there is none).
  void Restore();
  // Runs one round (the first call of a new run evaluates the untrained policy: round 0, after
  // any extraction) and persists it. Returns its metrics.
  RoundMetrics Step();
  // The budget is spent, or every goal reached config.target_success.
  bool Finished() const;
  // The last round that was evaluated (AgentConfig::eval_every); round 0 always is.
  const RoundMetrics& LastEvaluated() const;
  // `episodes` episodes of the current policy on goal `goal` (seeds DeriveSeed(stream_seed, k)).
  std::vector<Episode> Rollouts(int goal, const policy::ActConfig& act, uint64_t stream_seed, int episodes);
  // The current policy as a frozen snapshot (thread-safe to act with), and its action grid.
  std::unique_ptr<policy::PolicyActor> Snapshot() const;
  policy::ActionGrid grid() const { return Grid(); }

  const AgentConfig& config() const { return config_; }
  const GoalSet& goals() const { return goals_; }
  const RunDirectory& dir() const { return dir_; }
  const MetricsColumns& columns() const { return columns_; }
  const std::vector<RoundMetrics>& history() const { return history_; }
  const std::map<std::string, int64_t>& rewards_per_subgoal() const { return per_subgoal_; }
  const ExtractionStats& extraction() const { return extraction_; }
  double session_seconds() const { return session_s_; }

 private:
  void Evaluate(RoundMetrics& m);
  // The action grid the run's cells live on (the policy's K over the env's workspace).
  policy::ActionGrid Grid() const { return {config_.policy.grid, config_.env.workspace_half}; }
  double RunBc(int round, int steps);
  // Adds an Infer outcome's prefixes; `own_goal` is the goal the episodes were collected for (-1:
  // none, as for stored episodes with captions_are_goals).
  void AddPrefixes(const std::vector<Episode>& episodes, const InferOutcome& outcome, int own_goal);
  void ExtractAndTransfer(RoundMetrics& m);
  void AppendToStore(const std::vector<Episode>& episodes, int round, int goal);
  // BC after the Infer phase: the round's steps, or a re-initialisation and its steps.
  double TrainRound(int round);
  void Persist(const RoundMetrics& m);

  AgentConfig config_;
  GoalSet goals_;
  std::shared_ptr<const vlm::Detector> detector_;
  RunDirectory dir_;
  std::string run_id_, vlm_sha256_;
  CollectorFactory factory_;
  bool read_only_;
  MetricsColumns columns_;
  std::unique_ptr<StackEnv> prototype_;  // owns the compiled scene the actors copy
  std::unique_ptr<policy::BcTrainer> trainer_;
  std::unique_ptr<TaskBuffer> buffer_;
  std::vector<int> goal_ids_;
  std::unique_ptr<EpisodeCollector> collector_;
  std::unique_ptr<store::LifelongStore> store_;
  std::vector<int64_t> goal_episodes_;  // training episodes collected per goal (its stream's counter)
  int64_t next_reset_ = 0;              // buffer size at which the policy is re-initialised next
  int resets_ = 0;
  std::vector<RoundMetrics> history_;
  std::map<std::string, int64_t> per_subgoal_;
  RoundMetrics totals_;  // counters carried from round to round
  ExtractionStats extraction_;
  double session_s_ = 0;
  double checkpoint_s_ = 0;  // the last Persist's time, reported in the next row (RoundMetrics::checkpoint_s)
};

}  // namespace lcagent::agent
