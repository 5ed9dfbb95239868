// Skill learning (paper, section 5.3): one policy for the sub-goal skills, by hindsight
// relabeling in language, in a run directory (`lcagent train-skills`): the Collect & Infer round
// loop (agent/round_loop.h) with one goal per skill.
//
// Round r:
//   Collect  N episodes, the skill of each drawn in proportion to 1.1 - its last greedy success
//            (the weak skills get the episodes; skill g's episodes form their own stream), each
//            conditioned on its skill's goal (SkillGoals) and ended by its caption (SkillTask).
//   Infer    InferRewards against every skill's caption with every_reward: each caption the VLM
//            (or the annotator, for the oracle) first detects at o_t makes the prefix up to t a
//            sample conditioned on that caption, whichever skill the episode was collected for;
//            the env reward (the episode's own caption, by the predicate) counts for its skill.
//            BC minibatches draw each skill's samples equally often (balance_rewards).
//            When the buffer has grown by reset_growth since the last time (skills.h), the policy
//            is re-initialised and trained reset_bc_steps on the whole buffer instead.
//   Evaluate per skill, eval_episodes greedy episodes on fixed seeds: success = the caption holds.
//   Persist  one metrics.csv row, then a checkpoint.
// With a store (agent.store), every round is appended to it and round 0 first extracts from it
// for all the skills at once (agent/extraction.h, the same relabeling).
//
// Directory SKILLS/: the common layout (core/run_directory.h) and
//   skills.json          the skills in goal order: caption text, slug; the VLM they were trained with
//   metrics.csv          one row per round: counters, success per skill, timings
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/collector.h"
#include "agent/extraction.h"
#include "agent/round_metrics.h"
#include "core/run_directory.h"
#include "skills/skills.h"

namespace lcagent::agent {
class RoundLoop;
}

namespace lcagent::skills {

// How errors name a skills directory and the command that starts one (core/run_directory.h).
RunKind SkillsDirectoryKind();

class SkillRun {
 public:
  // Starts a run in `dir` (must not exist or be empty; nothing is overwritten).
  static std::unique_ptr<SkillRun> Create(const SkillsConfig& config, const std::string& dir,
                                          agent::CollectorFactory factory = nullptr);
  // Continues from the newest checkpoint (`max_env_steps` > 0: the new budget).
  static std::unique_ptr<SkillRun> Resume(const std::string& dir, int64_t max_env_steps = 0,
                                          agent::CollectorFactory factory = nullptr);
  ~SkillRun();

  // One round (the first evaluates the untrained policy, after any extraction). Its success is
  // per skill, in skill order; eval_success is their mean.
  agent::RoundMetrics Step();
  // The budget is spent, or every skill reached agent.target_success.
  bool Finished() const;

  const std::vector<agent::RoundMetrics>& history() const;
  const std::vector<Caption>& skills() const { return skills_; }
  const SkillsConfig& config() const { return config_; }
  const std::string& dir() const;
  double session_seconds() const;
  const agent::ExtractionStats& extraction() const;
  // Mean pairwise cosine of the VLM's raw caption embeddings (why the goals are centred: SkillGoals).
  double mean_caption_cosine() const { return mean_caption_cosine_; }
  // metrics.csv's header for these skills.
  std::string CsvHeader() const;

 private:
  SkillRun() = default;
  static std::unique_ptr<SkillRun> Build(const SkillsConfig& config, const std::string& dir, std::string run_id,
                                         agent::CollectorFactory factory);

  SkillsConfig config_;
  std::vector<Caption> skills_;
  double mean_caption_cosine_ = 0;
  std::unique_ptr<agent::RoundLoop> loop_;
};

}  // namespace lcagent::skills
