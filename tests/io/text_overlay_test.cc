#include "io/text_overlay.h"

#include <algorithm>
#include <array>
#include <climits>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "error_of.h"
#include "temp_dir.h"
#include "test_image.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;
using lcagent::testing::ErrorOf;

constexpr std::array<uint8_t, 3> kWhite{255, 255, 255};

RgbImage Filled(int w, int h, uint8_t value) {
  RgbImage img(w, h);
  std::fill(img.pixels.begin(), img.pixels.end(), value);
  return img;
}

using testing::Pattern;

bool SamePixel(const RgbImage& a, int ax, int ay, const RgbImage& b, int bx, int by) {
  return std::equal(a.at(ax, ay), a.at(ax, ay) + 3, b.at(bx, by));
}

// One font for the whole binary: loading it is the slow part and a renderer is immutable.
const TextRenderer& Text() {
  static const TextRenderer text;
  return text;
}

TEST(TextOverlay, DefaultFontIsADejaVuFileThatExists) {
  const std::string path = DefaultFontPath();
  EXPECT_THAT(path, HasSubstr("/usr/share/fonts/truetype/dejavu/DejaVuSans"));
  EXPECT_TRUE(std::filesystem::is_regular_file(path));
  EXPECT_EQ(Text().font_path(), path);
}

TEST(TextOverlay, HelloChangesAntialiasedPixelsOnlyInsideItsBox) {
  const RgbImage before = Filled(200, 60, 40);
  RgbImage img = before;
  const int x = 17, y = 11, h = 20;
  const int width = Text().Width("Hello", h), line = Text().LineHeight(h);
  EXPECT_EQ(Text().Draw(img, x, y, "Hello", h, kWhite), x + width);
  ASSERT_EQ(img.pixels.size(), before.pixels.size());
  int changed = 0, full = 0, partial = 0;
  for (int py = 0; py < img.height; ++py) {
    for (int px = 0; px < img.width; ++px) {
      if (SamePixel(img, px, py, before, px, py)) continue;
      ++changed;
      EXPECT_TRUE(px >= x && px < x + width && py >= y && py < y + line) << "pixel (" << px << ", " << py
                                                                         << ") outside the text box";
      const uint8_t* p = img.at(px, py);
      EXPECT_TRUE(p[0] == p[1] && p[1] == p[2]) << "white over grey stays grey";
      EXPECT_GT(p[0], 40) << "blending white only brightens";
      (p[0] == 255 ? full : partial)++;
    }
  }
  EXPECT_GT(changed, 100);  // five letters at 20 px
  EXPECT_GT(full, 20);      // the stems are solid
  EXPECT_GT(partial, 20);   // and the edges antialiased
  // The ink spans most of the box: the box is not just generously large.
  int first_column = img.width, last_column = -1;
  for (int py = 0; py < img.height; ++py) {
    for (int px = 0; px < img.width; ++px) {
      if (!SamePixel(img, px, py, before, px, py)) first_column = std::min(first_column, px), last_column = std::max(last_column, px);
    }
  }
  EXPECT_LE(first_column, x + 3);
  EXPECT_GE(last_column, x + width - 4);
}

TEST(TextOverlay, WidthGrowsWithLengthAndPixelHeightAndIsKerned) {
  EXPECT_LT(Text().Width("Hell", 14), Text().Width("Hello", 14));
  EXPECT_LT(Text().Width("Hello", 14), Text().Width("Hello world", 14));
  const int small = Text().Width("Hello world", 14), large = Text().Width("Hello world", 28);
  EXPECT_GT(large, small * 18 / 10);
  EXPECT_LT(large, small * 22 / 10);
  EXPECT_LT(Text().LineHeight(14), Text().LineHeight(28));
  EXPECT_GE(Text().LineHeight(14), 14);
  EXPECT_LE(Text().LineHeight(14), 18);
  // Kerning: DejaVu Sans tucks the "o" under the "T" (about 6 pixels at 40 px).
  EXPECT_LT(Text().Width("To", 40), Text().Width("T", 40) + Text().Width("o", 40) - 2);
}

TEST(TextOverlay, EmptyStringDrawsNothingAndHasWidthZero) {
  EXPECT_EQ(Text().Width("", 14), 0);
  const RgbImage before = Pattern(40, 20);
  RgbImage img = before;
  EXPECT_EQ(Text().Draw(img, 5, 3, "", 14, kWhite), 5);
  EXPECT_EQ(img.pixels, before.pixels);
}

TEST(TextOverlay, FarOutsideCoordinatesChangeNothing) {
  const RgbImage before = Pattern(64, 32);
  const std::vector<std::pair<int, int>> places = {
      {-1000, 5}, {5, -1000}, {64, 0}, {0, 32}, {1000, 1000}, {INT_MIN, INT_MIN}, {INT_MAX, INT_MAX},
      {INT_MIN, 0}, {0, INT_MAX}, {INT_MAX - 3, 0}, {-Text().Width("Hello", 14), 0}, {0, -Text().LineHeight(14)}};
  for (const auto& [x, y] : places) {
    RgbImage img = before;
    Text().Draw(img, x, y, "Hello", 14, kWhite);
    EXPECT_EQ(img.width, 64);
    EXPECT_EQ(img.height, 32);
    EXPECT_EQ(img.pixels, before.pixels) << "drawn at (" << x << ", " << y << ")";
  }
}

// Drawn partly outside, the visible part is exactly what a larger canvas shows there: clipping
// cuts the text, it does not shift or drop it.
TEST(TextOverlay, PartlyVisibleTextIsDrawnClipped) {
  const int w = 60, h = 24, pad = 100, ph = 20;
  const std::string text = "Hello world";
  const int tw = Text().Width(text, ph), th = Text().LineHeight(ph);
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{-tw / 3, -th / 3}, {w - 15, h - 8}, {-5, 10}}) {
    RgbImage small = Filled(w, h, 30);
    RgbImage big = Filled(w + 2 * pad, h + 2 * pad, 30);
    Text().Draw(small, x, y, text, ph, kWhite);
    Text().Draw(big, pad + x, pad + y, text, ph, kWhite);
    ASSERT_EQ(small.width, w);
    ASSERT_EQ(small.height, h);
    int changed = 0;
    for (int py = 0; py < h; ++py) {
      for (int px = 0; px < w; ++px) {
        ASSERT_TRUE(SamePixel(small, px, py, big, pad + px, pad + py)) << "at (" << x << ", " << y << ")";
        changed += small.at(px, py)[0] != 30;
      }
    }
    EXPECT_GT(changed, 10) << "the visible part is drawn, at (" << x << ", " << y << ")";
  }
}

TEST(TextOverlay, BandKeepsTheImageAndAddsAnEvenBandWithText) {
  const RgbImage img = Pattern(200, 31);  // odd: the band keeps the parity of the image's height
  TextStyle style;
  style.background = {10, 20, 30};
  const RgbImage out = WithTextBand(img, {"sub-goal 1/3", "score 0.91"}, Text(), style);
  ASSERT_EQ(out.width, 200);
  const int band = out.height - img.height;
  EXPECT_EQ(band % 2, 0);
  EXPECT_GE(band, 2 * Text().LineHeight(style.pixel_height) + 2 * style.margin);
  EXPECT_LE(band, 2 * Text().LineHeight(style.pixel_height) + 2 * style.margin + 1);
  EXPECT_TRUE(std::equal(img.pixels.begin(), img.pixels.end(), out.pixels.begin()));
  int text_pixels_per_line[2] = {0, 0};
  for (int y = img.height; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const uint8_t* p = out.at(x, y);
      if (p[0] == 10 && p[1] == 20 && p[2] == 30) continue;
      const int top = img.height + style.margin, line_height = Text().LineHeight(style.pixel_height);
      ASSERT_TRUE(y >= top && y < top + 2 * line_height && x >= style.margin)
          << "ink at (" << x << ", " << y << ") outside the two lines";
      ++text_pixels_per_line[(y - top) / line_height];
    }
  }
  EXPECT_GT(text_pixels_per_line[0], 30);
  EXPECT_GT(text_pixels_per_line[1], 30);
  // One 13-pixel line: line height plus margins is odd for DejaVu, so here the rounding shows.
  style.pixel_height = 13;
  const int raw = Text().LineHeight(13) + 2 * style.margin;
  EXPECT_EQ(WithTextBand(img, {"x"}, Text(), style).height, img.height + raw + raw % 2);
  EXPECT_EQ(WithTextBand(Pattern(8, 6), {}, Text(), style).height, 6 + 2 * style.margin);
}

TEST(TextOverlay, OverlongLineIsCutWithDotsBeforeTheRightMargin) {
  const RgbImage img = Filled(120, 20, 90);
  TextStyle style;
  const std::string line = "sub-goal 2/4: The red object is on top of the blue object";
  ASSERT_GT(Text().Width(line, style.pixel_height), 120);
  const RgbImage out = WithTextBand(img, {line}, Text(), style);
  int drawn = 0;
  for (int y = img.height; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const bool ink = out.at(x, y)[0] != 0;
      drawn += ink;
      EXPECT_FALSE(ink && x >= out.width - style.margin) << "ink at (" << x << ", " << y << ") in the right margin";
    }
  }
  EXPECT_GT(drawn, 50);
  // The band is exactly that of some prefix followed by "...", i.e. the line was cut, not clipped.
  bool matched = false;
  for (size_t k = 0; k <= line.size() && !matched; ++k) {
    matched = WithTextBand(img, {line.substr(0, k) + "..."}, Text(), style).pixels == out.pixels;
  }
  EXPECT_TRUE(matched);
  // A band too narrow for "..." gets the dots that fit, still inside its margins.
  const RgbImage narrow = WithTextBand(Filled(14, 4, 90), {line}, Text(), style);
  int narrow_drawn = 0;
  for (int y = 4; y < narrow.height; ++y) {
    for (int x = 0; x < 14; ++x) {
      narrow_drawn += narrow.at(x, y)[0] != 0;
      if (x >= 14 - style.margin) {
        EXPECT_EQ(narrow.at(x, y)[0], 0) << "at (" << x << ", " << y << ")";
      }
    }
  }
  EXPECT_GT(narrow_drawn, 0);
}

TEST(TextOverlay, BadArgumentsAreErrors) {
  RgbImage img = Filled(10, 10, 0);
  EXPECT_THAT(ErrorOf([&] { Text().Draw(img, 0, 0, "a", 0, kWhite); }), HasSubstr("pixel_height 0"));
  EXPECT_THAT(ErrorOf([&] { Text().Width("a", 5000); }), HasSubstr("pixel_height 5000"));
  TextStyle style;
  style.margin = -1;
  EXPECT_THAT(ErrorOf([&] { WithTextBand(img, {"a"}, Text(), style); }), HasSubstr("margin -1"));
  EXPECT_THAT(ErrorOf([&] { WithTextBand(RgbImage(), {"a"}, Text()); }), HasSubstr("empty"));
}

// Text the font cannot show still takes room and draws something ('?'), and invalid UTF-8 does
// not throw or read past the string.
TEST(TextOverlay, NonAsciiAndInvalidUtf8DrawAsSomething) {
  EXPECT_EQ(Text().Width("\xff", 14), Text().Width("?", 14));
  EXPECT_EQ(Text().Width("\xe2\x82", 14), Text().Width("??", 14));  // truncated 3-byte sequence
  EXPECT_EQ(Text().Width("\x01", 14), Text().Width("?", 14));
  EXPECT_GT(Text().Width("\xc3\xa9", 14), 0);  // e-acute, in DejaVu
  RgbImage img = Filled(40, 20, 0);
  Text().Draw(img, 0, 0, "\xff\xc3", 14, kWhite);
  EXPECT_NE(img.pixels, Filled(40, 20, 0).pixels);
}

class TextOverlayFontFile : public ::testing::Test {
 protected:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  const lcagent::testing::TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

TEST_F(TextOverlayFontFile, MissingFontNamesThePath) {
  const std::string path = Path("no_such_font.ttf");
  const std::string msg = ErrorOf([&] { TextRenderer text(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("no such file"));
}

TEST_F(TextOverlayFontFile, TextFileIsNotAFont) {
  const std::string path = Path("notes.ttf");
  std::ofstream(path) << "this is a text file, not a font\n";
  const std::string msg = ErrorOf([&] { TextRenderer text(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("not a TrueType/OpenType font"));
}

TEST_F(TextOverlayFontFile, TruncatedFontIsAnError) {
  std::ifstream in(DefaultFontPath(), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 4096u);
  const std::string path = Path("cut.ttf");
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string msg = ErrorOf([&] { TextRenderer text(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("truncated"));
}

TEST_F(TextOverlayFontFile, DirectoryIsNotAFont) {
  EXPECT_THAT(ErrorOf([&] { TextRenderer text(dir_.string()); }), HasSubstr("not a regular file"));
}

}  // namespace
}  // namespace lcagent
