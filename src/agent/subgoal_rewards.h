// Where the Infer phase's sub-goal detections come from: the VLM, the annotator, or nowhere.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "agent/episode.h"
#include "core/caption.h"

namespace lcagent::agent {

// The reward signals of a run (`lcagent train --rewards`).
enum class RewardSource {
  kVlm,     // ours: the VLM scores each observation against the plan's sub-goals (+ env reward)
  kEnv,     // baseline: the environment's sparse reward only
  kOracle,  // the annotator's true captions instead of the VLM (+ env reward): the VLM's cost
};

// "vlm", "env", "oracle".
std::string RewardSourceName(RewardSource source);
// Parses a name; throws lcagent::Error listing the accepted names.
RewardSource ParseRewardSource(std::string_view name);
// RewardSourceName for config field lists (core/config_fields.h).
inline std::string EnumName(RewardSource source) { return RewardSourceName(source); }
// ParseRewardSource for config field lists (core/config_fields.h).
inline void ParseEnum(std::string_view name, RewardSource* source) { *source = ParseRewardSource(name); }
// True when the source needs rendered, embedded observations.
inline bool NeedsImages(RewardSource source) { return source == RewardSource::kVlm; }

// The plan's sub-goals as the detector sees them.
struct SubgoalSet {
  std::vector<Caption> captions;         // in plan order
  std::vector<std::vector<float>> text;  // VLM text embeddings (L2-normalised), one per caption
  double gamma = 0.8;                    // detection threshold on the cosine
};

// detections[t][g] for t = 0 .. T: sub-goal g holds in o_t according to `source` (kEnv: rows of
// zero length). kVlm needs the episode's embeddings (throws lcagent::Error naming the episode
// when they are missing or of another size).
std::vector<std::vector<bool>> DetectSubgoals(const Episode& episode, RewardSource source, const SubgoalSet& subgoals);

// Cosine of two L2-normalised vectors of equal length (their dot product).
float Cosine(const float* a, const float* b, int n);

}  // namespace lcagent::agent
