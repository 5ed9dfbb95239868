// Text drawn onto RGB images with a TrueType font (stb_truetype, DejaVu from fonts-dejavu-core),
// for labelling video frames: the scheduler's videos carry the active sub-goal and the VLM score
// on every frame, so a viewer can see why the agent switched goals without a log at hand.
//
// Glyphs are rasterised antialiased from the font file, not from a built-in bitmap font, so any
// pixel height reads well. Single lines only: callers pass one string per line.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/image.h"

namespace lcagent {

// Path of the default font: the first of DejaVuSans.ttf, DejaVuSansMono.ttf under
// /usr/share/fonts/truetype/dejavu that exists; throws lcagent::Error naming the paths tried and
// the fix (install fonts-dejavu-core: scripts/install-deps.sh) when none does.
std::string DefaultFontPath();

// Look of a text band (WithTextBand).
struct TextStyle {
  int pixel_height = 14;                          // font size: ascent - descent, in pixels
  std::array<uint8_t, 3> color{255, 255, 255};    // text
  std::array<uint8_t, 3> background{0, 0, 0};     // band
  int margin = 4;                                 // pixels left of and above/below the text
};

// One loaded font. Immutable after construction, so one renderer may be shared by threads and
// copies are cheap (they share the font data). Glyphs are rasterised on every Draw: a frame's
// two lines cost far less than encoding the frame, and a glyph cache would be mutable state.
class TextRenderer {
 public:
  // Loads the font at `font_path` ("" = DefaultFontPath()); throws lcagent::Error naming the path
  // for a missing or unreadable file or one stb_truetype cannot parse (e.g. not a font). Fonts
  // are trusted input: the checks catch a wrong or truncated file, not a crafted one.
  explicit TextRenderer(const std::string& font_path = "");

  // Draws UTF-8 `text` with its top-left at (x, y), alpha-blending the antialiased glyph coverage
  // in `color` over the image. Writes only pixels inside both the image and the text's box
  // [x, x + Width) x [y, y + LineHeight), so any x, y (negative, far outside) is safe and a
  // partly visible text is drawn clipped. Codepoints the font lacks, control characters and
  // invalid UTF-8 bytes are drawn as '?'. Returns the x after the last glyph (x + Width).
  // Throws lcagent::Error on an inconsistent image or a pixel_height outside [1, 1024].
  int Draw(RgbImage& image, int x, int y, std::string_view text, int pixel_height,
           std::array<uint8_t, 3> color) const;
  // Advance width of `text` in pixels, with kerning, rounded up; 0 for "".
  int Width(std::string_view text, int pixel_height) const;
  // Height of one line: ascent - descent + line gap, in pixels, rounded up.
  int LineHeight(int pixel_height) const;

  const std::string& font_path() const { return font_path_; }

 private:
  struct Font;  // the font data and stb_truetype's view of it (text_overlay.cc)
  std::string font_path_;
  std::shared_ptr<const Font> font_;
};

// A copy of `image` with a band below it, in style.background, holding `lines` (one text line
// each, left-aligned at style.margin, in style.color); a line too wide for the image (less both
// margins) is cut and ends in "..." so that it fits. The band is lines.size() * LineHeight +
// 2 * margin pixels high, rounded up to an even number, so an even-sized frame stays even-sized
// for yuv420p video (VideoWriter rejects odd sizes). Throws lcagent::Error on an inconsistent
// image, a negative margin or a pixel_height outside [1, 1024].
RgbImage WithTextBand(const RgbImage& image, const std::vector<std::string>& lines, const TextRenderer& text,
                      const TextStyle& style = {});

}  // namespace lcagent
