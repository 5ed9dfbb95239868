// Line plots as PNG images (learning curves, data-size studies) without Python: axes with ticks and
// tick labels, linear or logarithmic scales, several series with markers, colours and a legend,
// text in the built-in bitmap font (io/bitmap_font.h).
//
//   PlotSpec spec;
//   spec.title = "VLM vs dataset size"; spec.x_label = "pairs"; spec.y_label = "score"; spec.log_x = true;
//   WriteLinePlot("study.png", spec, {{"precision", sizes, precision, PlotColor(0)},
//                                     {"recall", sizes, recall, PlotColor(1), PlotMarker::kSquare}});
//
// Layout: title on top, y label rotated on the left, x label below the tick labels, the legend in
// the corner of the plotting area that covers the fewest data points (or where PlotSpec says).
// Axis ranges default to the data's range padded by 5% (of the decades, on a log axis); ticks are
// at 1/2/5 x 10^k (linear) or at the decades with 2..9 minor ticks (log; labelled 2 and 5 as well
// when the axis spans less than two decades).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "io/bitmap_font.h"

namespace lcagent {

// The shape drawn at every data point of a series.
enum class PlotMarker { kNone, kCircle, kSquare, kTriangle, kDiamond };

// Where the legend box goes (inside the plotting area).
enum class LegendPosition { kAuto, kTopLeft, kTopRight, kBottomLeft, kBottomRight, kNone };

// The i-th colour of the default palette (matplotlib's "tab10": blue, orange, green, red, ...; cycles).
Rgb PlotColor(int i);

// One line: the points (x[i], y[i]) joined in order. A non-finite x or y breaks the line there.
struct PlotSeries {
  std::string label;                        // legend text; empty: left out of the legend
  std::vector<double> x, y;                 // equal lengths
  Rgb color = PlotColor(0);                 // line and marker colour
  PlotMarker marker = PlotMarker::kCircle;  // drawn at each point
  int line_width = 2;                       // pixels; 0: markers only
};

// Everything about a plot except its data.
struct PlotSpec {
  std::string title, x_label, y_label;     // empty: not drawn
  bool log_x = false, log_y = false;       // logarithmic axis (all its values must be > 0)
  std::optional<double> x_min, x_max;      // axis range; unset: from the data
  std::optional<double> y_min, y_max;
  int width = 640, height = 440;           // image size in pixels
  int font_scale = 2;                      // text size: 5x7 glyphs times this
  LegendPosition legend = LegendPosition::kAuto;
  bool grid = true;                        // light grid lines at the major ticks
};

// The data-to-pixel mapping of a laid-out plot.
struct PlotFrame {
  int left = 0, top = 0, right = 0, bottom = 0;  // plotting area, pixels (inclusive; y grows down)
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // axis ranges in data units
  bool log_x = false, log_y = false;
  int legend_left = -1, legend_top = -1, legend_right = -1, legend_bottom = -1;  // legend box; -1: none
  // Pixel column of data x (not clamped).
  double PixelX(double x) const;
  // Pixel row of data y (not clamped).
  double PixelY(double y) const;
};

// A tick on an axis: its value and label (empty for a minor tick).
struct PlotTick {
  double value = 0;
  std::string label;
};

// Ticks for the range [lo, hi] (lo < hi) of a linear or log axis (see the file comment).
std::vector<PlotTick> AxisTicks(double lo, double hi, bool log);

// Lays the plot out (margins from the text sizes, axis ranges from spec and data). Throws
// lcagent::Error naming the series on x/y of different lengths or a value <= 0 on a log axis, and
// on an image too small for its margins or an empty or inverted given range.
PlotFrame LayoutLinePlot(const PlotSpec& spec, const std::vector<PlotSeries>& series);

// Draws the plot into a new image of spec.width x spec.height (white background); errors as LayoutLinePlot.
RgbImage RenderLinePlot(const PlotSpec& spec, const std::vector<PlotSeries>& series);

// RenderLinePlot, written as a PNG at `png_path`; also throws lcagent::Error if the file cannot be written.
void WriteLinePlot(const std::string& png_path, const PlotSpec& spec, const std::vector<PlotSeries>& series);

}  // namespace lcagent
