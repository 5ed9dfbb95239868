#include "env/world_state.h"

namespace lcagent {

std::array<float, kStateSize> StateVector(const WorldState& s) {
  std::array<float, kStateSize> v{};
  for (int i = 0; i < kNumColors; ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(s.objects[i].pos[k]);
  for (int k = 0; k < 3; ++k) v[9 + k] = static_cast<float>(s.tool_pos[k]);
  if (s.held != kNothingHeld) v[12 + s.held] = 1.0f;
  return v;
}

void SetTouching(WorldState& s, Color a, Color b, bool touching) {
  s.object(a).touches[ColorIndex(b)] = touching;
  s.object(b).touches[ColorIndex(a)] = touching;
}

}  // namespace lcagent
