#include "agent/infer_rewards.h"

#include "agent/relabel.h"
#include "core/caption.h"

namespace lcagent::agent {

InferOutcome InferRewards(const std::vector<Episode>& episodes, const SubgoalSet& subgoals, const InferSettings& settings) {
  InferOutcome out;
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    const Episode& e = episodes[k];
    out.env_steps += e.actions();
    ++out.episodes;
    out.env_rewards += e.solved();
    const auto detections = DetectSubgoals(e, settings.rewards, subgoals);
    const auto rewards = FindRewards(detections, e.reward_step, settings.plan_order);
    std::vector<bool> rewarded(subgoals.captions.size(), false);
    for (const PrefixReward& r : rewards) {
      if (r.subgoal < 0) continue;
      rewarded[r.subgoal] = true;
      ++out.subgoal_rewards;
      ++out.rewards_per_subgoal[CaptionText(subgoals.captions[r.subgoal])];
      out.subgoal_rewards_true += e.truth[r.length][CaptionIndex(subgoals.captions[r.subgoal])];
    }
    if (settings.rewards != RewardSource::kEnv) {
      for (std::size_t g = 0; g < subgoals.captions.size(); ++g) {
        if (rewarded[g]) continue;
        const int c = CaptionIndex(subgoals.captions[g]);
        bool first_seen_later = false;
        for (std::size_t t = 1; t < e.truth.size() && !first_seen_later; ++t) first_seen_later = e.truth[t][c] && !e.truth[0][c];
        out.subgoal_missed += first_seen_later;
      }
    }
    for (const PrefixReward& p : settings.every_reward ? rewards : RewardedPrefixes(rewards)) {
      out.prefixes.push_back({k, p.length, p.subgoal + 1});
    }
  }
  return out;
}

bool BcHasWork(int64_t buffer_samples, int bc_steps) { return buffer_samples > 0 && bc_steps > 0; }

}  // namespace lcagent::agent
