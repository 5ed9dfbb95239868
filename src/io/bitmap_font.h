// A built-in 5x7 bitmap font for labelling images (plots, frames): printable ASCII, no files.
//
// Each glyph is 5 pixels wide: capitals and digits 7 rows tall, plus an eighth row for the
// descenders of g, j, p, q, y, ',' and ';'; characters advance by 6 pixels (one of spacing). All
// of it is scaled by an integer factor. Characters outside ' '..'~' are drawn as '?'.
#pragma once

#include <cstdint>
#include <string>

#include "core/image.h"

namespace lcagent {

// An 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb& a, const Rgb& b) { return !(a == b); }
};

// Text orientation: left to right, or rotated 90 degrees counter-clockwise (reads bottom to top).
enum class TextDirection { kHorizontal, kUp };

// Width in pixels of `text` drawn horizontally at `scale` (6 * scale per character, minus the trailing gap).
int TextWidth(const std::string& text, int scale = 1);

// Height in pixels of one line of text at `scale`, descenders included (8 * scale).
int TextHeight(int scale = 1);

// Whether glyph pixel (col, row) of character `c` is set (col 0..4, row 0..7; others: false).
bool GlyphPixel(char c, int col, int row);

// Draws `text` with its top-left corner at (x, y) (for kUp: the text's bounding box's top-left,
// the first character at the bottom); pixels outside the image are clipped.
void DrawText(RgbImage& image, int x, int y, const std::string& text, Rgb color, int scale = 1,
              TextDirection direction = TextDirection::kHorizontal);

}  // namespace lcagent
