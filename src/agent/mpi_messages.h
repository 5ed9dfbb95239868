// The MPI collect request and the actor ranks' stats as plain bytes (core/byte_stream.h): rank 0
// sends a CollectRequest, an actor rank answers with its episodes (agent/episode.h) and a
// CollectStats. No MPI and no torch here, so the decoders are unit-tested and fuzzed alone
// (tests/fuzz/). A decoder throws lcagent::Error on truncated or corrupt input, and on values no
// sender writes: a negative episode count or index, a temperature that is not a positive finite
// number, an epsilon outside [0, 1], a goal with a NaN or an infinity, negative or non-finite stats.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "agent/collector.h"

namespace lcagent::agent {

std::vector<uint8_t> SerializeCollectRequest(const CollectRequest& request);
CollectRequest DeserializeCollectRequest(const uint8_t* bytes, size_t size);

std::vector<uint8_t> SerializeCollectStats(const CollectStats& stats);
CollectStats DeserializeCollectStats(const uint8_t* bytes, size_t size);

}  // namespace lcagent::agent
