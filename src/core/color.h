// The three object colours of the stacking basket.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace lcagent {

// Object colour; the underlying value is the object's index in state vectors (red 0, green 1, blue 2).
enum class Color { kRed = 0, kGreen = 1, kBlue = 2 };

// Number of objects / colours in the scene.
inline constexpr int kNumColors = 3;

// All colours in index order.
inline constexpr std::array<Color, kNumColors> kAllColors = {Color::kRed, Color::kGreen, Color::kBlue};

// Lower-case colour word: "red", "green", "blue".
std::string_view ColorName(Color c);

// Parses a colour word (case-insensitive); throws lcagent::Error naming the word and the valid ones.
Color ParseColor(std::string_view word);

// Index of a colour in state vectors.
inline int ColorIndex(Color c) { return static_cast<int>(c); }

}  // namespace lcagent
