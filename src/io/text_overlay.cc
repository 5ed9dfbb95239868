#include "io/text_overlay.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "core/error.h"
#include "io/image_ops.h"

// The stb_truetype implementation is compiled here, once, with STBTT_STATIC so that every stbtt_*
// function is file-local: Debian's libstb.so (linked for stb_image in io/png.cc) exports its own
// stbtt_* symbols, and static copies can clash neither with those nor with a libstb without them.
// Static functions this file does not call would warn as unused.
#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_truetype.h>
#pragma GCC diagnostic pop

namespace lcagent {
namespace {

constexpr const char* kFontDir = "/usr/share/fonts/truetype/dejavu";
constexpr const char* kFontNames[] = {"DejaVuSans.ttf", "DejaVuSansMono.ttf"};
constexpr const char* kFontFix = "install fonts-dejavu-core: scripts/install-deps.sh";
constexpr int kMaxPixelHeight = 1024;  // beyond this a glyph bitmap is megabytes: surely a bug

void CheckPixelHeight(int pixel_height, const char* what) {
  if (pixel_height < 1 || pixel_height > kMaxPixelHeight) {
    throw Error(std::string(what) + ": pixel_height " + std::to_string(pixel_height) + " is outside [1, " +
                std::to_string(kMaxPixelHeight) + "]");
  }
}

// The codepoint of the UTF-8 sequence at s[i], advancing i past it; an invalid byte (stray
// continuation, truncated or overlong sequence, surrogate) reads as '?' and skips that one byte,
// so a cut string still draws its valid part.
char32_t NextCodepoint(std::string_view s, size_t& i) {
  const auto b = static_cast<unsigned char>(s[i]);
  int length = 0;
  char32_t cp = 0;
  if (b < 0x80) {
    ++i;
    return b;
  } else if ((b >> 5) == 0x6) {
    length = 2, cp = b & 0x1f;
  } else if ((b >> 4) == 0xe) {
    length = 3, cp = b & 0x0f;
  } else if ((b >> 3) == 0x1e) {
    length = 4, cp = b & 0x07;
  } else {
    ++i;
    return U'?';
  }
  if (s.size() - i < static_cast<size_t>(length)) {
    ++i;
    return U'?';
  }
  for (int k = 1; k < length; ++k) {
    const auto c = static_cast<unsigned char>(s[i + k]);
    if ((c >> 6) != 0x2) {
      ++i;
      return U'?';
    }
    cp = (cp << 6) | (c & 0x3f);
  }
  constexpr char32_t kMinOfLength[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMinOfLength[length] || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) {
    ++i;
    return U'?';
  }
  i += length;
  return cp;
}

uint16_t ReadBigEndian16(const unsigned char* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t ReadBigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// stb_truetype reads offsets from the file without range checks, so before handing it the data
// check that the table directory and every table it lists lie inside the file: that turns a
// truncated download into an error instead of a read past the buffer.
void CheckTablesInside(const std::vector<unsigned char>& data, int offset, const std::string& where) {
  const size_t size = data.size();
  const auto at = static_cast<size_t>(offset);
  if (at > size || size - at < 12) throw Error(where + "truncated: no room for the table directory");
  const size_t tables = ReadBigEndian16(data.data() + at + 4);
  if ((size - at - 12) / 16 < tables) {
    throw Error(where + "truncated: the table directory lists " + std::to_string(tables) +
                " tables but the file ends at byte " + std::to_string(size));
  }
  for (size_t t = 0; t < tables; ++t) {
    const unsigned char* entry = data.data() + at + 12 + 16 * t;
    const uint64_t start = ReadBigEndian32(entry + 8);
    const uint64_t length = ReadBigEndian32(entry + 12);
    if (start + length > size) {
      throw Error(where + "truncated: table '" + std::string(reinterpret_cast<const char*>(entry), 4) +
                  "' ends at byte " + std::to_string(start + length) + " but the file ends at byte " +
                  std::to_string(size));
    }
  }
}

int SaturateToInt(int64_t v) {
  return static_cast<int>(std::clamp<int64_t>(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

}  // namespace

// The font file's bytes and stb_truetype's parsed view of them (which points into `data`, hence
// one heap object that never moves, shared by copies of a TextRenderer).
struct TextRenderer::Font {
  std::vector<unsigned char> data;
  stbtt_fontinfo info{};
  int ascent = 0, descent = 0, line_gap = 0;  // font units, descent negative
  int question_glyph = 0;                     // drawn for what the font cannot show

  // A glyph laid out on a line: its index and pen position, in pixels right of the line's x.
  struct Placed {
    int glyph;
    double pen;
  };

  float Scale(int pixel_height) const { return stbtt_ScaleForPixelHeight(&info, static_cast<float>(pixel_height)); }

  int GlyphFor(char32_t cp) const {
    if (cp < 0x20 || (cp >= 0x7f && cp < 0xa0)) return question_glyph;  // control characters
    const int glyph = stbtt_FindGlyphIndex(&info, static_cast<int>(cp));
    return glyph != 0 ? glyph : question_glyph;
  }

  // Pen positions of the glyphs of `text`, kerned; *advance is the pen after the last one. Width
  // and Draw both go through here so that Draw's return value is exactly x + Width.
  std::vector<Placed> Layout(std::string_view text, float scale, double* advance) const {
    std::vector<Placed> placed;
    double pen = 0;
    int previous = -1;
    for (size_t i = 0; i < text.size();) {
      const int glyph = GlyphFor(NextCodepoint(text, i));
      if (previous >= 0) pen += scale * stbtt_GetGlyphKernAdvance(&info, previous, glyph);
      placed.push_back({glyph, pen});
      int glyph_advance = 0, left_bearing = 0;
      stbtt_GetGlyphHMetrics(&info, glyph, &glyph_advance, &left_bearing);
      pen += scale * glyph_advance;
      previous = glyph;
    }
    *advance = pen;
    return placed;
  }

  // Whole pixels covering `advance`; the small tolerance keeps float noise from adding a column.
  static int64_t WidthOf(double advance) { return std::max<int64_t>(0, static_cast<int64_t>(std::ceil(advance - 1e-4))); }
};

std::string DefaultFontPath() {
  std::string tried;
  for (const char* name : kFontNames) {
    const std::string path = std::string(kFontDir) + "/" + name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec)) return path;
    tried += (tried.empty() ? "" : ", ") + path;
  }
  throw Error(std::string("DefaultFontPath: no font found (tried ") + tried + "); " + kFontFix);
}

TextRenderer::TextRenderer(const std::string& font_path)
    : font_path_(font_path.empty() ? DefaultFontPath() : font_path) {
  const std::string where = "TextRenderer: font '" + font_path_ + "': ";
  std::error_code ec;
  if (!std::filesystem::exists(font_path_, ec)) {
    throw Error(where + "no such file (" + kFontFix + ", or pass an existing .ttf)");
  }
  if (!std::filesystem::is_regular_file(font_path_, ec)) throw Error(where + "not a regular file");
  auto font = std::make_shared<Font>();
  errno = 0;
  std::ifstream in(font_path_, std::ios::binary);
  if (!in) throw Error(where + "cannot open: " + std::strerror(errno));
  font->data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(where + "read failed: " + std::strerror(errno));
  if (font->data.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    throw Error(where + "file too large (" + std::to_string(font->data.size()) + " bytes)");
  }
  // stbtt_GetFontOffsetForIndex reads up to 16 bytes (a font collection's first offset).
  const int offset = font->data.size() < 16 ? -1 : stbtt_GetFontOffsetForIndex(font->data.data(), 0);
  if (offset < 0) {
    throw Error(where + "not a TrueType/OpenType font (no font signature in its first bytes; " +
                std::to_string(font->data.size()) + " bytes)");
  }
  CheckTablesInside(font->data, offset, where);
  if (stbtt_InitFont(&font->info, font->data.data(), offset) == 0) {
    throw Error(where + "stb_truetype cannot parse it (a required table is missing: cmap, head, hhea, hmtx, "
                "and glyf/loca or CFF)");
  }
  stbtt_GetFontVMetrics(&font->info, &font->ascent, &font->descent, &font->line_gap);
  if (font->ascent - font->descent <= 0) throw Error(where + "bad vertical metrics (ascent <= descent)");
  font->question_glyph = stbtt_FindGlyphIndex(&font->info, '?');  // 0 (.notdef box) if even '?' is missing
  font_ = std::move(font);
}

int TextRenderer::LineHeight(int pixel_height) const {
  CheckPixelHeight(pixel_height, "TextRenderer::LineHeight");
  const double units = font_->ascent - font_->descent + font_->line_gap;
  return static_cast<int>(std::ceil(font_->Scale(pixel_height) * units - 1e-4));
}

int TextRenderer::Width(std::string_view text, int pixel_height) const {
  CheckPixelHeight(pixel_height, "TextRenderer::Width");
  double advance = 0;
  font_->Layout(text, font_->Scale(pixel_height), &advance);
  return SaturateToInt(Font::WidthOf(advance));
}

int TextRenderer::Draw(RgbImage& image, int x, int y, std::string_view text, int pixel_height,
                       std::array<uint8_t, 3> color) const {
  CheckImage(image, "TextRenderer::Draw");
  CheckPixelHeight(pixel_height, "TextRenderer::Draw");
  const float scale = font_->Scale(pixel_height);
  double advance = 0;
  const std::vector<Font::Placed> placed = font_->Layout(text, scale, &advance);
  const int64_t width = Font::WidthOf(advance);
  // The clip rectangle, [x0, x1) x [y0, y1): the text's box within the image. 64-bit so that
  // x + width cannot overflow for any x.
  const int64_t x0 = std::max<int64_t>(x, 0), x1 = std::min<int64_t>(int64_t{x} + width, image.width);
  const int64_t y0 = std::max<int64_t>(y, 0), y1 = std::min<int64_t>(int64_t{y} + LineHeight(pixel_height), image.height);
  const int end_x = SaturateToInt(int64_t{x} + width);
  if (x0 >= x1 || y0 >= y1) return end_x;

  const int64_t baseline = int64_t{y} + std::lround(scale * font_->ascent);
  std::vector<unsigned char> coverage;  // one glyph's bitmap, reused
  for (const Font::Placed& p : placed) {
    // Whole pixels go into the origin, the fraction into stb's subpixel shift, so that glyph
    // spacing follows the fractional advances instead of drifting by rounding.
    const double whole = std::floor(p.pen);
    const auto shift = static_cast<float>(p.pen - whole);
    int bx0 = 0, by0 = 0, bx1 = 0, by1 = 0;
    stbtt_GetGlyphBitmapBoxSubpixel(&font_->info, p.glyph, scale, scale, shift, 0, &bx0, &by0, &bx1, &by1);
    const int w = bx1 - bx0, h = by1 - by0;
    if (w <= 0 || h <= 0) continue;  // a space
    const int64_t left = int64_t{x} + static_cast<int64_t>(whole) + bx0, top = baseline + by0;
    if (left >= x1 || left + w <= x0 || top >= y1 || top + h <= y0) continue;  // clipped away
    coverage.assign(static_cast<size_t>(w) * h, 0);
    stbtt_MakeGlyphBitmapSubpixel(&font_->info, coverage.data(), w, h, w, scale, scale, shift, 0, p.glyph);
    for (int64_t py = std::max(top, y0); py < std::min(top + h, y1); ++py) {
      const unsigned char* row = coverage.data() + static_cast<size_t>(py - top) * w;
      for (int64_t px = std::max(left, x0); px < std::min(left + w, x1); ++px) {
        const int a = row[px - left];
        if (a == 0) continue;
        uint8_t* out = image.at(static_cast<int>(px), static_cast<int>(py));
        for (int c = 0; c < 3; ++c) out[c] = static_cast<uint8_t>((out[c] * (255 - a) + color[c] * a + 127) / 255);
      }
    }
  }
  return end_x;
}

namespace {

// `line` if it fits in `available` pixels, else its longest prefix (cut at a codepoint, trailing
// spaces dropped) followed by "..." that does; as many dots as fit when not even "..." does.
std::string FitLine(const std::string& line, int available, const TextRenderer& text, int pixel_height) {
  if (text.Width(line, pixel_height) <= available) return line;
  std::vector<size_t> cuts;  // byte offsets where a codepoint starts, i.e. where a prefix may end
  for (size_t i = 0; i < line.size();) {
    cuts.push_back(i);
    NextCodepoint(line, i);
  }
  auto candidate = [&](size_t k) {
    std::string prefix = line.substr(0, cuts[k]);
    while (!prefix.empty() && prefix.back() == ' ') prefix.pop_back();
    return prefix + "...";
  };
  // Width grows with the prefix (every glyph advances the pen), so the longest fitting prefix is
  // found by bisection; the full line (k == cuts.size()) is known not to fit.
  if (text.Width(candidate(0), pixel_height) > available) {
    for (std::string dots : {"..", "."}) {
      if (text.Width(dots, pixel_height) <= available) return dots;
    }
    return "";
  }
  size_t lo = 0, hi = cuts.size();  // candidate(lo) fits; prefixes of length >= hi do not
  while (hi - lo > 1) {
    const size_t mid = lo + (hi - lo) / 2;
    if (text.Width(candidate(mid), pixel_height) <= available) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return candidate(lo);
}

}  // namespace

RgbImage WithTextBand(const RgbImage& image, const std::vector<std::string>& lines, const TextRenderer& text,
                      const TextStyle& style) {
  CheckImage(image, "WithTextBand");
  if (style.margin < 0) throw Error("WithTextBand: margin " + std::to_string(style.margin) + " is negative");
  const int line_height = text.LineHeight(style.pixel_height);
  int64_t band = static_cast<int64_t>(lines.size()) * line_height + 2 * int64_t{style.margin};
  band += band % 2;  // even, for yuv420p
  if (image.height + band > std::numeric_limits<int>::max() / 3 / image.width) {
    throw Error("WithTextBand: " + std::to_string(lines.size()) + " lines make the image too large (band " +
                std::to_string(band) + " pixels high)");
  }
  RgbImage out(image.width, image.height + static_cast<int>(band));
  std::copy(image.pixels.begin(), image.pixels.end(), out.pixels.begin());
  for (size_t i = image.pixels.size(); i < out.pixels.size(); i += 3) {
    std::copy(style.background.begin(), style.background.end(), out.pixels.begin() + i);
  }
  const int available = image.width - 2 * style.margin;
  if (available <= 0) return out;
  for (size_t i = 0; i < lines.size(); ++i) {
    const int y = image.height + style.margin + static_cast<int>(i) * line_height;
    text.Draw(out, style.margin, y, FitLine(lines[i], available, text, style.pixel_height), style.pixel_height,
              style.color);
  }
  return out;
}

}  // namespace lcagent
