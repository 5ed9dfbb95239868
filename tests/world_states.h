// World states that several env tests start from (a header, not a copy per test file).
#pragma once

#include "env/world_state.h"

namespace lcagent::testing {

inline constexpr Color R = Color::kRed, G = Color::kGreen, B = Color::kBlue;

// The three cubes on the basket floor in a row 10 cm apart (red, green, blue from -x), nothing held.
inline WorldState CubesApart() {
  WorldState s;
  for (Color c : kAllColors) {
    s.object(c).pos = {0.1 * (ColorIndex(c) - 1), 0, 0.025};
    s.object(c).touches_basket = true;
  }
  return s;
}

}  // namespace lcagent::testing
