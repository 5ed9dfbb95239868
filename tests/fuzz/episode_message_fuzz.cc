// Fuzz target: an episode message as rank 0 receives it from an actor rank (MPI) through
// DeserializeEpisodes (agent/episode.h), on core's length-checked ByteReader (core/byte_stream.h).
// Episodes that decode must encode (SerializeEpisodes) to the same bytes.
#include <cstdint>
#include <vector>

#include "agent/episode.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  return fuzz::Refusing([&] {
    const std::vector<agent::Episode> episodes = agent::DeserializeEpisodes(data, size);
    const std::vector<uint8_t> again = agent::SerializeEpisodes(episodes);
    fuzz::Check(again == std::vector<uint8_t>(data, data + size), "a decoded message encodes to the same bytes");
  });
}
