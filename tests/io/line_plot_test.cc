#include "io/line_plot.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/png.h"

namespace lcagent {
namespace {

using ::testing::HasSubstr;

Rgb PixelAt(const RgbImage& img, double x, double y) {
  const uint8_t* p = img.at(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  return {p[0], p[1], p[2]};
}

// Pixels of exactly `c` in the rectangle [x0, x1] x [y0, y1].
int CountColor(const RgbImage& img, int x0, int y0, int x1, int y1, Rgb c) {
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) n += PixelAt(img, x, y) == c;
  return n;
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

PlotSpec StudySpec() {
  PlotSpec spec;
  spec.title = "VLM vs dataset size";
  spec.x_label = "training pairs";
  spec.y_label = "held-out score";
  spec.log_x = true;
  return spec;
}

TEST(BitmapFontTest, GlyphsAndMetrics) {
  EXPECT_EQ(TextWidth("ab", 1), 11);
  EXPECT_EQ(TextWidth("", 3), 0);
  EXPECT_EQ(TextHeight(2), 16);
  EXPECT_TRUE(GlyphPixel('p', 0, 7) && !GlyphPixel('P', 0, 7));  // descender row
  EXPECT_TRUE(GlyphPixel('|', 2, 3));
  EXPECT_FALSE(GlyphPixel(' ', 2, 3));
  EXPECT_TRUE(GlyphPixel('L', 0, 6) && GlyphPixel('L', 4, 6) && !GlyphPixel('L', 4, 0));
  // Unknown characters are drawn as '?'.
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 5; ++c) EXPECT_EQ(GlyphPixel('\x01', c, r), GlyphPixel('?', c, r));
  // Rotated text: the first character's bottom row lands in the box's bottom-left.
  RgbImage img(20, 20);
  DrawText(img, 2, 2, "L", {255, 0, 0}, 1, TextDirection::kUp);
  // 'L' has its full-width bottom row (row 6); rotated CCW, row 6 becomes the column x = 2 + 6.
  for (int u = 0; u < 5; ++u) EXPECT_EQ(img.at(8, 2 + 4 - u)[0], 255) << u;
}

TEST(LinePlotTest, TicksAreNiceNumbers) {
  std::vector<std::string> labels;
  for (const PlotTick& t : AxisTicks(0.0, 1.0, false)) labels.push_back(t.label);
  EXPECT_THAT(labels, ::testing::ElementsAre("0.0", "0.2", "0.4", "0.6", "0.8", "1.0"));
  labels.clear();
  for (const PlotTick& t : AxisTicks(70, 14000, true))
    if (!t.label.empty()) labels.push_back(t.label);
  EXPECT_THAT(labels, ::testing::ElementsAre("100", "1000", "10000"));
  // Less than two decades: 2 and 5 are labelled too.
  labels.clear();
  for (const PlotTick& t : AxisTicks(15, 600, true))
    if (!t.label.empty()) labels.push_back(t.label);
  EXPECT_THAT(labels, ::testing::ElementsAre("20", "50", "100", "200", "500"));
}

TEST(LinePlotTest, WritesAPngWithSeriesWhereExpected) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) /
                            ("lcagent_line_plot_" + std::to_string(::getpid()) + ".png")).string();
  const std::vector<double> sizes = {100, 300, 1000, 3000, 10000};
  const Rgb blue = PlotColor(0), orange = PlotColor(1);
  const std::vector<PlotSeries> series = {
      {"precision", sizes, {0.91, 0.95, 0.956, 0.983, 0.99}, blue, PlotMarker::kCircle},
      {"recall", sizes, {0.73, 0.92, 0.928, 0.99, 0.995}, orange, PlotMarker::kSquare}};
  const PlotSpec spec = StudySpec();
  WriteLinePlot(path, spec, series);
  const RgbImage img = ReadPng(path);
  std::filesystem::remove(path);
  ASSERT_EQ(img.width, spec.width);
  ASSERT_EQ(img.height, spec.height);

  const PlotFrame f = LayoutLinePlot(spec, series);
  EXPECT_LT(f.x_min, 100);
  EXPECT_GT(f.x_max, 10000);
  // The x axis is logarithmic: 1000 lies halfway between 100 and 10000.
  EXPECT_NEAR(f.PixelX(1000), 0.5 * (f.PixelX(100) + f.PixelX(10000)), 1e-9);
  // Every point carries its series' marker; midpoints of segments carry the line colour.
  for (const PlotSeries& s : series) {
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      EXPECT_EQ(PixelAt(img, f.PixelX(s.x[i]), f.PixelY(s.y[i])), s.color) << s.label << " point " << i;
    }
  }
  const double mx = 0.5 * (f.PixelX(100) + f.PixelX(300)), my = 0.5 * (f.PixelY(0.73) + f.PixelY(0.92));
  EXPECT_EQ(PixelAt(img, mx, my), orange);
  // Background, outside the plotting area and away from the text, is white.
  EXPECT_EQ(PixelAt(img, spec.width - 2, spec.height - 2), (Rgb{255, 255, 255}));
  // The legend avoids the data (the curves rise to the top right) and shows both colours.
  ASSERT_GE(f.legend_left, 0);
  for (const PlotSeries& s : series) {
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      const double px = f.PixelX(s.x[i]), py = f.PixelY(s.y[i]);
      EXPECT_FALSE(px >= f.legend_left && px <= f.legend_right && py >= f.legend_top && py <= f.legend_bottom)
          << s.label << " point " << i << " under the legend";
    }
  }
  EXPECT_GT(CountColor(img, f.legend_left, f.legend_top, f.legend_right, f.legend_bottom, blue), 20);
  EXPECT_GT(CountColor(img, f.legend_left, f.legend_top, f.legend_right, f.legend_bottom, orange), 20);
  // Title text is drawn above the plotting area; the y label left of the tick labels.
  EXPECT_GT(CountColor(img, 0, 0, spec.width - 1, f.top - 1, {34, 34, 34}), 50);
  EXPECT_GT(CountColor(img, 0, f.top, 10 + TextHeight(2), f.bottom, {34, 34, 34}), 50);
}

TEST(LinePlotTest, RangesAndBreaks) {
  PlotSpec spec;
  spec.y_min = 0, spec.y_max = 1;
  spec.legend = LegendPosition::kNone;
  const PlotSeries s{"", {0, 1, 2, 3}, {0.5, NAN, 0.5, 2.0}, PlotColor(2), PlotMarker::kNone, 3};
  const PlotFrame f = LayoutLinePlot(spec, {s});
  EXPECT_EQ(f.y_min, 0);
  EXPECT_EQ(f.y_max, 1);
  EXPECT_EQ(f.legend_left, -1);
  const RgbImage img = RenderLinePlot(spec, {s});
  // NaN breaks the line: nothing between x = 0 and x = 2 at y = 0.5 except the grid.
  EXPECT_NE(PixelAt(img, f.PixelX(1), f.PixelY(0.5)), s.color);
  // The segment to y = 2 leaves the plot and is clipped at its top edge.
  EXPECT_EQ(CountColor(img, 0, 0, img.width - 1, f.top - 2, s.color), 0);
  EXPECT_GT(CountColor(img, f.left, f.top, f.right, f.bottom, s.color), 10);
}

TEST(LinePlotTest, BadInputIsAClearError) {
  PlotSpec spec = StudySpec();
  EXPECT_THAT(Message([&] { RenderLinePlot(spec, {{"recall", {1, 2}, {1}}}); }),
              HasSubstr("series 0 ('recall') has 2 x values but 1 y values"));
  EXPECT_THAT(Message([&] { RenderLinePlot(spec, {{"p", {0, 10}, {1, 2}}}); }), HasSubstr("x[0] = 0 on a log x axis"));
  spec.log_x = false;
  spec.y_min = 1, spec.y_max = 1;
  EXPECT_THAT(Message([&] { RenderLinePlot(spec, {}); }), HasSubstr("empty or inverted range"));
  PlotSpec tiny;
  tiny.width = 60, tiny.height = 40;
  EXPECT_THAT(Message([&] { RenderLinePlot(tiny, {}); }), HasSubstr("no room"));
  EXPECT_THAT(Message([&] { WriteLinePlot("/nonexistent_dir/plot.png", PlotSpec{}, {}); }), HasSubstr("/nonexistent_dir"));
}

}  // namespace
}  // namespace lcagent
