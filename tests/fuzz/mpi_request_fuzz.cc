// Fuzz target: the MPI collect request and stats messages (agent/mpi_messages.h), what an actor
// rank and rank 0 decode. Byte 0 picks the message; a message that decodes re-encodes to the same
// bytes.
#include <cstdint>
#include <vector>

#include "agent/mpi_messages.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lcagent;
  if (size < 1) return 0;
  const bool stats = data[0] & 1;
  const uint8_t* bytes = data + 1;
  const size_t n = size - 1;
  return fuzz::Refusing([&] {
    const std::vector<uint8_t> again = stats ? agent::SerializeCollectStats(agent::DeserializeCollectStats(bytes, n))
                                             : agent::SerializeCollectRequest(agent::DeserializeCollectRequest(bytes, n));
    // A task's text may be written another way than it was read ("Stack the red object on the blue
    // object" for another spelling), so only the stats are compared byte for byte; a request must
    // decode again.
    if (stats) {
      fuzz::Check(again == std::vector<uint8_t>(bytes, bytes + n), "stats re-encode to the same bytes");
    } else {
      fuzz::Must("a re-encoded request decodes", [&] { agent::DeserializeCollectRequest(again.data(), again.size()); });
    }
  });
}
