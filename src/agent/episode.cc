#include "agent/episode.h"

#include <cstring>
#include <string>

#include "core/byte_stream.h"

namespace lcagent::agent {
namespace {

constexpr uint32_t kMagic = 0x4c434550;  // "LCEP"

}  // namespace

std::vector<uint8_t> SerializeEpisodes(const std::vector<Episode>& episodes) {
  ByteWriter w;
  w.Put(kMagic);
  w.Put<uint64_t>(episodes.size());
  for (const Episode& e : episodes) {
    w.Put(e.index);
    w.Put(e.reset_seed);
    w.PutVector(e.states);
    w.PutVector(e.truth);
    w.PutVector(e.cells);
    w.PutVector(e.embeddings);
    w.Put<int32_t>(e.embed_dim);
    w.Put<int32_t>(e.reward_step);
    w.PutVector(e.physics);
    w.Put<int32_t>(e.physics_size);
    w.PutVector(e.images);
  }
  return std::move(w.out);
}

std::vector<Episode> DeserializeEpisodes(const uint8_t* bytes, size_t size) {
  ByteReader r(bytes, size, "episode message");
  if (r.Get<uint32_t>() != kMagic) r.Fail("the magic number");
  const uint64_t n = r.Get<uint64_t>();
  if (n > size) r.Fail(std::to_string(n) + " episodes");
  std::vector<Episode> episodes(n);
  for (Episode& e : episodes) {
    e.index = r.Get<int64_t>();
    e.reset_seed = r.Get<uint64_t>();
    e.states = r.GetVector<std::array<float, kStateSize>>();
    e.truth = r.GetVector<CaptionTruth>();
    e.cells = r.GetVector<int32_t>();
    e.embeddings = r.GetVector<float>();
    e.embed_dim = r.Get<int32_t>();
    e.reward_step = r.Get<int32_t>();
    e.physics = r.GetVector<double>();
    e.physics_size = r.Get<int32_t>();
    e.images = r.GetVector<uint8_t>();
    const size_t obs = e.cells.size() + 1;
    if (e.states.size() != obs || e.truth.size() != obs || e.reward_step < 0 ||
        e.reward_step > static_cast<int>(e.cells.size()) || e.embed_dim < 0 ||
        e.embeddings.size() != (e.embed_dim ? obs * e.embed_dim : 0) || e.physics_size < 0 ||
        e.physics.size() != obs * size_t(e.physics_size) || e.images.size() % obs != 0) {
      r.Fail("episode " + std::to_string(e.index) + "'s lengths (states " + std::to_string(e.states.size()) +
             ", actions " + std::to_string(e.cells.size()) + ")");
    }
  }
  r.ExpectEnd();
  return episodes;
}

}  // namespace lcagent::agent
