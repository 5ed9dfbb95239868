// One collected episode: what an actor sends to the learner (paper: (s_t, o_t, a_t, g_i)).
//
// Observations are not kept as pixels: the actor that rendered o_t embeds it with the VLM right
// away (a 128-float row instead of two 128x128 RGB views), so rounds stay small in memory and in
// MPI messages. The annotator's captions ride along as ground truth, for the oracle baseline and
// for measuring the precision of the VLM's rewards. Plain data, no torch.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/caption.h"
#include "env/world_state.h"

namespace lcagent::agent {

// Per-observation ground truth: the 9 caption truths in AllCaptions() order.
using CaptionTruth = std::array<bool, kNumCaptions>;

// An episode of T actions: T+1 observations o_0..o_T, T actions a_0..a_{T-1}.
struct Episode {
  int64_t index = 0;                                 // global episode number within its stream
  uint64_t reset_seed = 0;                           // StackEnv::Reset seed
  std::vector<std::array<float, kStateSize>> states;  // s_0 .. s_T (StateVector layout)
  std::vector<CaptionTruth> truth;                   // annotator captions of o_0 .. o_T
  std::vector<int32_t> cells;                        // a_0 .. a_{T-1} as action-grid cells
  std::vector<float> embeddings;                     // VLM image embeddings, (T+1) x embed_dim, or empty
  int embed_dim = 0;                                 // columns of `embeddings` (0 when not embedded)
  int reward_step = 0;                               // actions after which the env reward came; 0: none
  // Only when the collect request records them (the lifelong store, store/lifelong_store.h):
  std::vector<double> physics;   // (T+1) x physics_size: StackEnv::PhysicsState of o_0 .. o_T
  int physics_size = 0;
  std::vector<uint8_t> images;   // (T+1) x cameras x H x W x 3: every observation rendered

  // Number of actions T.
  int actions() const { return static_cast<int>(cells.size()); }
  // True when the environment rewarded the episode (the task was solved).
  bool solved() const { return reward_step > 0; }
};

// Bytes of a list of episodes (for MPI messages); the inverse checks every length and throws
// lcagent::Error on a truncated or corrupt message.
std::vector<uint8_t> SerializeEpisodes(const std::vector<Episode>& episodes);
std::vector<Episode> DeserializeEpisodes(const uint8_t* bytes, size_t size);

}  // namespace lcagent::agent
