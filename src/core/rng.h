// Seeding: every stream of randomness derives from the run's seed, so runs reproduce.
#pragma once

#include <cstdint>

namespace lcagent {

// A well-mixed seed for sub-stream `stream` of `base` (splitmix64), e.g. one per episode or env.
inline uint64_t DeriveSeed(uint64_t base, uint64_t stream) {
  uint64_t z = base + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace lcagent
