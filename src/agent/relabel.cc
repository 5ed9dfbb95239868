#include "agent/relabel.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace lcagent::agent {

std::vector<PrefixReward> FindRewards(const std::vector<std::vector<bool>>& detections, int reward_step,
                                      bool plan_order) {
  const int observations = static_cast<int>(detections.size());
  if (reward_step < 0 || (reward_step > 0 && reward_step >= std::max(observations, 1))) {
    throw Error("FindRewards: reward after " + std::to_string(reward_step) + " actions, but the episode has " +
                std::to_string(observations) + " observations");
  }
  const size_t subgoals = detections.empty() ? 0 : detections[0].size();
  for (int t = 0; t < observations; ++t) {
    if (detections[t].size() != subgoals) {
      throw Error("FindRewards: observation " + std::to_string(t) + " has " + std::to_string(detections[t].size()) +
                  " sub-goal detections, observation 0 has " + std::to_string(subgoals));
    }
  }
  std::vector<PrefixReward> rewards;
  if (reward_step > 0) rewards.push_back({reward_step, -1});
  if (plan_order) {
    int from = 1;
    for (size_t g = 0; g < subgoals; ++g) {
      int t = from;
      while (t < observations && !detections[t][g]) ++t;
      if (t == observations) break;  // not reached: no later sub-goal counts
      rewards.push_back({t, static_cast<int>(g)});
      from = t;
    }
  } else {
    for (size_t g = 0; g < subgoals; ++g) {
      for (int t = 0; t < observations; ++t) {
        if (detections[t][g]) {
          if (t > 0) rewards.push_back({t, static_cast<int>(g)});
          break;  // first detection only
        }
      }
    }
  }
  std::sort(rewards.begin(), rewards.end(), [](const PrefixReward& a, const PrefixReward& b) {
    return a.length != b.length ? a.length < b.length : a.subgoal < b.subgoal;
  });
  return rewards;
}

std::vector<PrefixReward> RewardedPrefixes(const std::vector<PrefixReward>& rewards) {
  std::vector<PrefixReward> prefixes;
  for (const PrefixReward& r : rewards) {
    if (prefixes.empty() || prefixes.back().length != r.length) prefixes.push_back(r);
  }
  return prefixes;
}

}  // namespace lcagent::agent
