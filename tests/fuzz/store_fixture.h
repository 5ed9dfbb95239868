// The store the store fuzz targets read and the seed writer fills: one meta (cameras, images and
// physics sizes small enough that a seed shard is a few kilobytes) and episodes drawn from a seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "store/lifelong_store.h"

namespace lcagent::fuzz {

// The SHA-256 that the seed shards' embeddings claim (any lower-case hex would do).
inline const std::string kStoreSha = "5ea1ed5ea1ed5ea1ed5ea1ed5ea1ed5ea1ed5ea1ed5ea1ed5ea1ed5ea1ed5ea1";

inline store::StoreMeta StoreMeta() {
  store::StoreMeta m;
  m.env_args = {{"env_name", "lcagent-basket"}, {"type", 4}, {"env_version", "0.1.0"},
                {"env_kwargs", {{"horizon", 4}, {"cameras", {"front"}}, {"camera_width", 4}, {"camera_height", 4}}}};
  m.physics_size = 3;
  m.cameras = {"front"};
  m.image_height = m.image_width = 4;
  return m;
}

// An episode of `actions` steps for StoreMeta() (images of its camera included), its values drawn
// from `seed`; with embeddings of `embed_dim` when > 0.
inline store::StoredEpisode StoreEpisode(uint64_t seed, int actions, int embed_dim) {
  const store::StoreMeta meta = StoreMeta();
  store::StoredEpisode e;
  e.task = "Stack the red object on the blue object";
  e.seed = DeriveSeed(seed, 1);
  e.run = "fuzz";
  e.episode = static_cast<int64_t>(seed);
  e.reward_step = seed % 2 ? actions : 0;
  uint64_t k = 2;
  auto uniform = [&] { return static_cast<float>(DeriveSeed(seed, k++) >> 40) / float(1 << 24) - 0.5f; };
  for (int t = 0; t < actions; ++t) e.actions.push_back({uniform() * 0.3f, uniform() * 0.3f});
  for (int t = 0; t <= actions; ++t) {
    std::array<float, store::kObsStateSize> s{};
    for (float& x : s) x = uniform();
    e.obs_state.push_back(s);
    std::array<uint8_t, kNumCaptions> c{};
    for (uint8_t& x : c) x = uniform() > 0.2f ? 1 : 0;
    e.captions.push_back(c);
    for (int i = 0; i < meta.physics_size; ++i) e.physics.push_back(uniform());
    for (int i = 0; i < meta.image_height * meta.image_width * 3; ++i) e.images.push_back(static_cast<uint8_t>(k++ * 37));
    for (int i = 0; i < embed_dim; ++i) e.embeddings.push_back(uniform());
  }
  e.embed_dim = embed_dim;
  return e;
}

}  // namespace lcagent::fuzz
