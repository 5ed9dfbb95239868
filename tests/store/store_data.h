// Test data of the lifelong store: a meta with or without images, and episodes whose every field
// is drawn from a seed (pseudo-random floats and bytes, so compression and layout mistakes show).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "store/lifelong_store.h"

namespace lcagent::testing {

inline constexpr int kTestPhysicsSize = 7;
inline constexpr int kTestImageSize = 16;

// A store meta like the agent's: robomimic env_args with the env config and cameras.
inline store::StoreMeta TestMeta(bool images, int image_size = kTestImageSize) {
  store::StoreMeta m;
  const std::vector<std::string> cameras = {"front_left", "front_right"};
  m.env_args = {{"env_name", "lcagent-basket"},
                {"type", 4},
                {"env_version", "0.1.0"},
                {"env_kwargs",
                 {{"horizon", 10},
                  {"workspace_half", 0.17},
                  {"cameras", cameras},
                  {"camera_width", image_size},
                  {"camera_height", image_size}}}};
  m.physics_size = kTestPhysicsSize;
  if (images) {
    m.cameras = cameras;
    m.image_height = m.image_width = image_size;
  }
  return m;
}

// Uniform in [0, 1) from a counter-based stream.
inline double Uniform(uint64_t seed, uint64_t i) { return static_cast<double>(DeriveSeed(seed, i) >> 11) * 0x1.0p-53; }

// An episode of `actions` steps drawn from `seed`, shaped for `meta`, embedded (dim `embed_dim`) when > 0.
inline store::StoredEpisode TestEpisode(uint64_t seed, int actions, const store::StoreMeta& meta, int embed_dim = 0) {
  store::StoredEpisode e;
  const int obs = actions + 1;
  uint64_t k = 0;
  static const char* kTasks[] = {"Grasp the red object", "Stack the red object on the blue object",
                                 "Put the green object on the red object"};
  e.task = kTasks[DeriveSeed(seed, 999) % 3];
  e.seed = DeriveSeed(seed, 1000);  // full 64-bit, as the collectors' reset seeds
  e.run = "run-" + std::to_string(seed % 5);
  e.episode = static_cast<int64_t>(seed);
  e.reward_step = DeriveSeed(seed, 1001) % 2 ? actions : 0;
  for (int t = 0; t < actions; ++t) {
    e.actions.push_back(
        {static_cast<float>(Uniform(seed, k++) * 0.34 - 0.17), static_cast<float>(Uniform(seed, k++) * 0.34 - 0.17)});
  }
  for (int t = 0; t < obs; ++t) {
    std::array<float, store::kObsStateSize> s{};
    for (float& x : s) x = static_cast<float>(Uniform(seed, k++) - 0.5);
    e.obs_state.push_back(s);
    std::array<uint8_t, kNumCaptions> c{};
    for (uint8_t& x : c) x = Uniform(seed, k++) < 0.3 ? 1 : 0;
    e.captions.push_back(c);
  }
  for (int i = 0; i < obs * meta.physics_size; ++i) e.physics.push_back(Uniform(seed, k++) * 2 - 1);
  const size_t image_bytes = static_cast<size_t>(obs) * meta.cameras.size() * meta.image_height * meta.image_width * 3;
  for (size_t i = 0; i < image_bytes; ++i) e.images.push_back(static_cast<uint8_t>(DeriveSeed(seed, k++ + 7) >> 56));
  if (embed_dim > 0) {
    e.embed_dim = embed_dim;
    for (int i = 0; i < obs * embed_dim; ++i) e.embeddings.push_back(static_cast<float>(Uniform(seed, k++) * 2 - 1));
  }
  return e;
}

// Whether two vectors hold the same bytes (bit-exact, -0.0 and NaN payloads included).
template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Expects `got` to equal `want` field by field, bit-exact; images compared only when `images`.
inline void ExpectSameEpisode(const store::StoredEpisode& got, const store::StoredEpisode& want, bool images,
                              bool embeddings, const std::string& what) {
  EXPECT_EQ(got.task, want.task) << what;
  EXPECT_EQ(got.seed, want.seed) << what;
  EXPECT_EQ(got.run, want.run) << what;
  EXPECT_EQ(got.episode, want.episode) << what;
  EXPECT_EQ(got.reward_step, want.reward_step) << what;
  EXPECT_TRUE(SameBits(got.actions, want.actions)) << what << ": actions";
  EXPECT_TRUE(SameBits(got.obs_state, want.obs_state)) << what << ": obs_state";
  EXPECT_TRUE(SameBits(got.captions, want.captions)) << what << ": captions";
  EXPECT_TRUE(SameBits(got.physics, want.physics)) << what << ": physics";
  if (images) {
    EXPECT_TRUE(SameBits(got.images, want.images)) << what << ": images";
  } else {
    EXPECT_TRUE(got.images.empty()) << what << ": images read without asking";
  }
  if (embeddings) {
    EXPECT_EQ(got.embed_dim, want.embed_dim) << what;
    EXPECT_TRUE(SameBits(got.embeddings, want.embeddings)) << what << ": embeddings";
  } else {
    EXPECT_TRUE(got.embeddings.empty()) << what;
  }
}

}  // namespace lcagent::testing
