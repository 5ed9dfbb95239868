// Images that several tests compare (a header, not a copy per test file).
#pragma once

#include <cstdint>

#include "core/image.h"

namespace lcagent::testing {

// A deterministic image where every pixel and channel differs from its neighbours, so a
// misplaced copy shows.
inline RgbImage Pattern(int w, int h) {
  RgbImage img(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = img.at(x, y);
      p[0] = static_cast<uint8_t>(x * 7 + y * 3);
      p[1] = static_cast<uint8_t>(x * 13 + y * 29 + 5);
      p[2] = static_cast<uint8_t>((x ^ y) * 11);
    }
  }
  return img;
}

}  // namespace lcagent::testing
