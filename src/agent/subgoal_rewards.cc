#include "agent/subgoal_rewards.h"

#include <string>

#include "core/error.h"

namespace lcagent::agent {

std::string RewardSourceName(RewardSource source) {
  switch (source) {
    case RewardSource::kVlm: return "vlm";
    case RewardSource::kEnv: return "env";
    case RewardSource::kOracle: return "oracle";
  }
  return "?";
}

RewardSource ParseRewardSource(std::string_view name) {
  for (RewardSource s : {RewardSource::kVlm, RewardSource::kEnv, RewardSource::kOracle}) {
    if (name == RewardSourceName(s)) return s;
  }
  throw Error("unknown reward source '" + std::string(name) +
              "'; use vlm (VLM sub-goal rewards + env reward), env (env reward only) or oracle "
              "(annotator sub-goal rewards + env reward)");
}

float Cosine(const float* a, const float* b, int n) {
  float s = 0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

std::vector<std::vector<bool>> DetectSubgoals(const Episode& episode, RewardSource source, const SubgoalSet& subgoals) {
  const size_t observations = episode.states.size();
  const size_t g_count = source == RewardSource::kEnv ? 0 : subgoals.captions.size();
  std::vector<std::vector<bool>> detections(observations, std::vector<bool>(g_count, false));
  if (source == RewardSource::kOracle) {
    for (size_t t = 0; t < observations; ++t) {
      for (size_t g = 0; g < g_count; ++g) detections[t][g] = episode.truth[t][CaptionIndex(subgoals.captions[g])];
    }
  } else if (source == RewardSource::kVlm) {
    const int d = episode.embed_dim;
    if (d == 0 || episode.embeddings.size() != observations * d) {
      throw Error("episode " + std::to_string(episode.index) +
                  " has no VLM embeddings of its observations (collected without rendering?)");
    }
    for (size_t g = 0; g < g_count; ++g) {
      if (static_cast<int>(subgoals.text[g].size()) != d) {
        throw Error("sub-goal '" + CaptionText(subgoals.captions[g]) + "' has a " +
                    std::to_string(subgoals.text[g].size()) + "-d text embedding, the images " + std::to_string(d) +
                    "-d ones");
      }
    }
    for (size_t t = 0; t < observations; ++t) {
      for (size_t g = 0; g < g_count; ++g) {
        detections[t][g] = Cosine(episode.embeddings.data() + t * d, subgoals.text[g].data(), d) > subgoals.gamma;
      }
    }
  }
  return detections;
}

}  // namespace lcagent::agent
