#include "core/color.h"

#include "core/error.h"
#include "core/text.h"

namespace lcagent {

std::string_view ColorName(Color c) {
  switch (c) {
    case Color::kRed: return "red";
    case Color::kGreen: return "green";
    case Color::kBlue: return "blue";
  }
  return "?";
}

Color ParseColor(std::string_view word) {
  const std::string w = ToLower(word);
  for (Color c : kAllColors) {
    if (w == ColorName(c)) return c;
  }
  throw Error("unknown colour '" + std::string(word) + "': the objects are red, green and blue");
}

}  // namespace lcagent
