#include "agent/checkpoint_state.h"

#include <limits>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lcagent::agent {
namespace {

// `v` as a count in [0, max]; throws naming the key.
int64_t Count(const nlohmann::json& v, const std::string& key, const std::string& source,
              int64_t max = std::numeric_limits<int64_t>::max()) {
  const bool fits = v.is_number_unsigned() ? v.get<uint64_t>() <= static_cast<uint64_t>(max)
                                           : v.is_number_integer() && v.get<int64_t>() >= 0 && v.get<int64_t>() <= max;
  if (!fits) {
    throw Error(source + ": \"" + key + "\" must be a whole number in 0.." + std::to_string(max) + ", got " + v.dump() +
                "; the checkpoint is corrupt (start the run afresh with another --out)");
  }
  return v.get<int64_t>();
}

// The per-goal episode counters, under the key the run that wrote them used.
std::vector<int64_t> GoalEpisodes(const nlohmann::json& state, const std::string& source) {
  for (const char* key : {"goal_episodes", "skill_episodes"}) {
    if (!state.contains(key)) continue;
    const nlohmann::json& list = state.at(key);
    if (!list.is_array()) throw Error(source + ": \"" + key + "\" must be a list of counts, got " + list.dump());
    std::vector<int64_t> counts;
    for (size_t i = 0; i < list.size(); ++i) counts.push_back(Count(list[i], std::string(key) + "[" + std::to_string(i) + "]", source));
    return counts;
  }
  if (!state.contains("episodes")) throw Error(source + ": no \"goal_episodes\" (nor an older \"episodes\"); the checkpoint is corrupt");
  return {Count(state.at("episodes"), "episodes", source)};
}

}  // namespace

CheckpointCounters ParseCheckpointState(const nlohmann::json& state, const CheckpointExpectation& expect,
                                        const std::string& source) {
  if (!state.is_object()) throw Error(source + ": must be a JSON object, got " + state.dump().substr(0, 80));
  CheckpointCounters c;
  if (!state.contains("round")) throw Error(source + ": no \"round\"; the checkpoint is corrupt");
  c.round = static_cast<int>(Count(state.at("round"), "round", source, std::numeric_limits<int>::max()));
  c.goal_episodes = GoalEpisodes(state, source);
  if (c.goal_episodes.size() != expect.goals) {
    throw Error(source + " counts episodes of " + std::to_string(c.goal_episodes.size()) + " goals, the config lists " +
                std::to_string(expect.goals) + "; the checkpoint is corrupt or of another run");
  }
  c.next_reset = state.contains("next_reset") ? Count(state.at("next_reset"), "next_reset", source) : expect.reset_samples;
  if (expect.reset_samples > 0 && c.next_reset < 1) {
    throw Error(source + ": \"next_reset\" " + std::to_string(c.next_reset) +
                " with re-initialisations on (it must be >= 1); the checkpoint is corrupt");
  }
  c.resets = state.contains("resets")
                 ? static_cast<int>(Count(state.at("resets"), "resets", source, std::numeric_limits<int>::max()))
                 : 0;
  if (state.contains("rewards_per_subgoal")) {
    const nlohmann::json& per = state.at("rewards_per_subgoal");
    if (!per.is_object()) throw Error(source + ": \"rewards_per_subgoal\" must be an object of counts, got " + per.dump());
    for (const auto& [caption, n] : per.items()) {
      c.rewards_per_subgoal[caption] = Count(n, "rewards_per_subgoal." + caption, source);
    }
  }
  return c;
}

}  // namespace lcagent::agent
