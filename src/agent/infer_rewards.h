// The Infer phase of one Collect & Infer round as a pure function (collect_infer.h): the round's
// episodes relabelled against the plan's sub-goals (and the env reward) into the rewarded
// prefixes to append to the task buffer, the reward counters, and whether BC runs after it.
// No torch, no buffer, no files: the run applies the outcome.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "agent/episode.h"
#include "agent/subgoal_rewards.h"

namespace lcagent::agent {

// How the round relabels (AgentConfig's fields of the same names).
struct InferSettings {
  RewardSource rewards = RewardSource::kVlm;
  bool plan_order = false;  // relabel.h FindRewards
  // One prefix per reward, each credited to its own source, instead of one per distinct length
  // (RewardedPrefixes): hindsight relabeling in language, where every sub-goal reached is a goal
  // of its own (the skill runs, skill_run.h), so two rewards of one length are two samples.
  bool every_reward = false;
};

// One prefix to append to the task buffer.
struct PrefixToAdd {
  std::size_t episode = 0;  // index into the round's episodes
  int length = 0;           // samples of the prefix
  int source = 0;           // reward source: 0 the env reward, 1 + g sub-goal g
};

// What the Infer phase makes of a round's episodes.
struct InferOutcome {
  int64_t env_steps = 0;             // actions of the round's episodes
  int64_t episodes = 0;              // episodes of the round
  int64_t env_rewards = 0;           // episodes the env rewarded
  int64_t subgoal_rewards = 0;       // sub-goal rewards given (first detections)
  int64_t subgoal_rewards_true = 0;  // ... of which the annotator agrees at that observation
  int64_t subgoal_missed = 0;        // sub-goal first occurrences (annotator) that earned no reward
  std::map<std::string, int64_t> rewards_per_subgoal;  // sub-goal rewards per caption text
  std::vector<PrefixToAdd> prefixes;                   // in episode order, then by length
};

// Relabels `episodes` (DetectSubgoals, FindRewards, RewardedPrefixes). With the env reward only,
// no sub-goal counts as missed. Throws lcagent::Error as DetectSubgoals does (a VLM source
// without embeddings).
InferOutcome InferRewards(const std::vector<Episode>& episodes, const SubgoalSet& subgoals, const InferSettings& settings);

// Whether a BC phase (after the Infer phase, or during the next Collect with async_bc) has
// anything to do: a buffer with samples and bc_steps > 0.
bool BcHasWork(int64_t buffer_samples, int bc_steps);

}  // namespace lcagent::agent
