// Skill learning (paper, section 5.3): one policy for the sub-goal skills, by hindsight
// relabeling in language, in a run directory (`lcagent train-skills`).
//
// Round r:
//   Collect  N episodes, the skill of each drawn in proportion to 1.1 - its last greedy success
//            (the weak skills get the episodes; skill g's episodes form their own
//            stream, so what episode k of skill g does depends only on the policy and k), each
//            conditioned on its skill's caption embedding and ended by its caption (SkillTask).
//   Infer    InferRewards against every skill's caption with every_reward: each caption the VLM
//            (or the annotator, for the oracle) first detects at o_t makes the prefix up to t a
//            sample conditioned on that caption, whichever skill the episode was collected for;
//            the env reward (the episode's own caption, by the predicate) counts for its skill.
//            BC minibatches draw each skill's samples equally often (balance_rewards).
//            When the buffer has grown by reset_growth since the last time (skills.h), the policy
//            is re-initialised and trained reset_bc_steps on the whole buffer instead.
//   Evaluate per skill, eval_episodes greedy episodes on fixed seeds: success = the caption holds.
//   Persist  one metrics.csv row, then a checkpoint (as a task run, run_files.h).
// With a store (agent.store), every round is appended to it and round 0 first extracts from it
// for all the skills at once (extraction.h, the same relabeling).
//
// Directory SKILLS/:
//   config.json          SkillsConfig, written once
//   skills.json          the skills in goal order: caption text, slug
//   metrics.csv          one row per round: counters, success per skill, timings
//   policy.safetensors   the latest policy
//   checkpoints/         as a task run's (trainer, buffer, state.json with the per-skill counters)
//   extraction.json      with a store that held episodes: what round 0 extracted
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/collect_infer.h"
#include "agent/skills.h"
#include "agent/subgoal_rewards.h"

namespace lcagent::agent {

// One metrics.csv row of a skill run.
struct SkillRoundMetrics {
  int round = 0;
  int64_t env_steps = 0, episodes = 0, buffer_samples = 0, buffer_prefixes = 0;
  int64_t env_rewards = 0;           // training episodes whose own skill succeeded
  int64_t subgoal_rewards = 0;       // relabeled rewards (first detections of any skill's caption)
  int64_t subgoal_rewards_true = 0;  // ... that the annotator agrees with
  double reward_precision = 0;       // NaN when none
  std::vector<double> success;       // greedy success per skill, in skill order
  double mean_success = 0, min_success = 0;
  double bc_loss = 0, collect_s = 0, infer_s = 0, bc_s = 0, eval_s = 0, wall_s = 0;
  double steps_per_s = 0;            // this round's env steps / (collect + infer + bc), not in the CSV
};

class SkillRun {
 public:
  // Starts a run in `dir` (must not exist or be empty; nothing is overwritten).
  static std::unique_ptr<SkillRun> Create(const SkillsConfig& config, const std::string& dir,
                                          CollectorFactory factory = nullptr);
  // Continues from the newest checkpoint (`max_env_steps` > 0: the new budget).
  static std::unique_ptr<SkillRun> Resume(const std::string& dir, int64_t max_env_steps = 0,
                                          CollectorFactory factory = nullptr);
  ~SkillRun();

  // One round (the first evaluates the untrained policy, after any extraction).
  SkillRoundMetrics Step();
  // The budget is spent, or every skill reached agent.target_success.
  bool Finished() const;

  const std::vector<SkillRoundMetrics>& history() const { return history_; }
  const std::vector<Caption>& skills() const { return skills_; }
  const SkillsConfig& config() const { return config_; }
  const std::string& dir() const { return dir_; }
  double session_seconds() const { return session_s_; }
  const ExtractionStats& extraction() const { return extraction_; }
  // Mean pairwise cosine of the VLM's raw caption embeddings (why the goals are centred: SkillGoals).
  double mean_caption_cosine() const { return mean_caption_cosine_; }
  // metrics.csv's header for these skills.
  std::string CsvHeader() const;

 private:
  SkillRun(SkillsConfig config, std::string dir, CollectorFactory factory);
  void Init();
  void Evaluate(SkillRoundMetrics& m);
  double RunBc(int round, int steps);
  // Adds an Infer outcome's prefixes: source 0 (the env reward) to `own_skill` (-1: dropped, as
  // for stored episodes of other tasks), source 1 + g to skill g; one sample set per skill and length.
  void AddPrefixes(const std::vector<Episode>& episodes, const InferOutcome& outcome, int own_skill);
  void ExtractAndTransfer(SkillRoundMetrics& m);
  void Persist(const SkillRoundMetrics& m);
  void LoadCheckpoint();
  std::string CsvRow(const SkillRoundMetrics& m) const;
  SkillRoundMetrics ParseRow(const std::string& line, const std::string& source) const;

  SkillsConfig config_;
  std::string dir_;
  CollectorFactory factory_;
  std::vector<Caption> skills_;
  std::unique_ptr<StackEnv> prototype_;
  std::shared_ptr<const vlm::Detector> detector_;
  SubgoalSet captions_;  // every skill's caption: what relabeling detects (the raw text embeddings)
  std::vector<std::vector<float>> goals_;  // the policy's goal of each skill (SkillGoals)
  std::vector<int> goal_ids_;
  std::unique_ptr<policy::BcTrainer> trainer_;
  std::unique_ptr<TaskBuffer> buffer_;
  std::unique_ptr<EpisodeCollector> collector_;
  std::unique_ptr<store::LifelongStore> store_;
  std::string run_id_, vlm_sha256_;
  std::vector<int64_t> skill_episodes_;  // training episodes collected per skill (its stream's counter)
  int64_t next_reset_ = 0;               // buffer size at which the policy is re-initialised next
  int resets_ = 0;
  std::vector<SkillRoundMetrics> history_;
  SkillRoundMetrics totals_;
  ExtractionStats extraction_;
  double session_s_ = 0;
  double mean_caption_cosine_ = 0;
};

}  // namespace lcagent::agent
