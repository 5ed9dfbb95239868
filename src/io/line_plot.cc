#include "io/line_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "io/png.h"

namespace lcagent {
namespace {

constexpr Rgb kWhite{255, 255, 255}, kText{34, 34, 34}, kAxis{51, 51, 51}, kGrid{225, 225, 225},
    kLegendBorder{160, 160, 160};
constexpr int kPad = 10;         // outer margin, pixels
constexpr int kMajorTick = 5;    // tick lengths, pixels
constexpr int kMinorTick = 3;
constexpr int kSwatch = 30;      // legend line sample length

void SetPixel(RgbImage& img, int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  uint8_t* p = img.at(x, y);
  p[0] = c.r, p[1] = c.g, p[2] = c.b;
}

void FillRect(RgbImage& img, int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) SetPixel(img, x, y, c);
}

void StrokeRect(RgbImage& img, int x0, int y0, int x1, int y1, Rgb c) {
  for (int x = x0; x <= x1; ++x) SetPixel(img, x, y0, c), SetPixel(img, x, y1, c);
  for (int y = y0; y <= y1; ++y) SetPixel(img, x0, y, c), SetPixel(img, x1, y, c);
}

// A filled disc of diameter `width` centred on (cx, cy) (the pen of a line).
void Stamp(RgbImage& img, int cx, int cy, int width, Rgb c) {
  const double r = 0.5 * width;
  const int R = static_cast<int>(std::ceil(r));
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx)
      if (width <= 1 ? (dx == 0 && dy == 0) : dx * dx + dy * dy <= r * r) SetPixel(img, cx + dx, cy + dy, c);
}

// Clips the segment to the rectangle (Liang-Barsky); false when nothing is left.
bool ClipSegment(double& x0, double& y0, double& x1, double& y1, double left, double top, double right, double bottom) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const std::array<double, 4> p = {-dx, dx, -dy, dy}, q = {x0 - left, right - x0, y0 - top, bottom - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const double ax = x0 + t0 * dx, ay = y0 + t0 * dy, bx = x0 + t1 * dx, by = y0 + t1 * dy;
  x0 = ax, y0 = ay, x1 = bx, y1 = by;
  return true;
}

// A line of pen width `width` (Bresenham with a round pen).
void DrawLine(RgbImage& img, double fx0, double fy0, double fx1, double fy1, int width, Rgb c) {
  int x0 = static_cast<int>(std::lround(fx0)), y0 = static_cast<int>(std::lround(fy0));
  const int x1 = static_cast<int>(std::lround(fx1)), y1 = static_cast<int>(std::lround(fy1));
  const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1, dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  while (true) {
    Stamp(img, x0, y0, width, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

void DrawMarker(RgbImage& img, int cx, int cy, PlotMarker m, int r, Rgb c) {
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      bool on = false;
      switch (m) {
        case PlotMarker::kNone: return;
        case PlotMarker::kCircle: on = dx * dx + dy * dy <= r * r + r / 2; break;
        case PlotMarker::kSquare: on = std::abs(dx) < r && std::abs(dy) < r; break;
        case PlotMarker::kDiamond: on = std::abs(dx) + std::abs(dy) <= r; break;
        case PlotMarker::kTriangle:  // apex up, base at dy = r - 1
          on = dy <= r - 1 && 2 * std::abs(dx) <= dy + r;
          break;
      }
      if (on) SetPixel(img, cx + dx, cy + dy, c);
    }
  }
}

double Axis(double v, bool log) { return log ? std::log10(v) : v; }

std::string FormatNumber(double v, int decimals) {
  const double a = std::abs(v);
  char buf[64];
  if (a != 0 && (a >= 1e6 || a < 1e-4)) {
    const int e = static_cast<int>(std::floor(std::log10(a) + 1e-9));
    const double m = v / std::pow(10.0, e);
    if (std::abs(m - std::round(m)) < 1e-9) std::snprintf(buf, sizeof buf, "%de%d", static_cast<int>(std::round(m)), e);
    else std::snprintf(buf, sizeof buf, "%.2ge%d", m, e);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), v);
  }
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("0.", 1) == std::string::npos) s.erase(0, 1);  // "-0.0" -> "0.0"
  return s;
}

// A number for error messages.
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Decimals that show a log tick value exactly (0.05 -> 2, 200 -> 0).
int LogDecimals(double v) { return std::max(0, -static_cast<int>(std::floor(std::log10(v) + 1e-9))); }

struct Range {
  double lo, hi;
};

// Axis range from the given limits and the data (padded by 5% where not given).
Range AxisRange(const std::vector<double>& values, bool log, std::optional<double> given_lo,
                std::optional<double> given_hi, const char* axis) {
  const std::string what = std::string("line plot: ") + axis + " axis: ";
  if ((given_lo && !std::isfinite(*given_lo)) || (given_hi && !std::isfinite(*given_hi)))
    throw Error(what + "range limits must be finite");
  if (log && ((given_lo && *given_lo <= 0) || (given_hi && *given_hi <= 0)))
    throw Error(what + "a log axis needs positive range limits");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) lo = std::min(lo, v), hi = std::max(hi, v);
  if (values.empty()) lo = log ? 1 : 0, hi = log ? 10 : 1;
  if (given_lo) lo = *given_lo;
  if (given_hi) hi = *given_hi;
  if (given_lo && given_hi && !(lo < hi)) throw Error(what + "empty or inverted range [" + Num(lo) + ", " + Num(hi) + "]");
  double a = Axis(lo, log), b = Axis(hi, log);
  if (b < a) {  // only one end given, and the data lie beyond it
    if (given_lo) b = a + 1;
    else a = b - 1;
  }
  if (a == b) {
    const double d = log ? 0.5 : (a == 0 ? 0.5 : 0.1 * std::abs(a));
    if (!given_lo) a -= d;
    if (!given_hi) b += d;
    if (a == b) b = a + 2 * d;
  }
  const double pad = 0.05 * (b - a);
  if (!given_lo) a -= pad;
  if (!given_hi) b += pad;
  return log ? Range{std::pow(10.0, a), std::pow(10.0, b)} : Range{a, b};
}

// Tick label positions that do not collide: keeps every k-th label, k = 1, 2, ...
void ThinLabels(std::vector<PlotTick>& ticks, const std::vector<double>& pos, const std::vector<int>& extent, int gap) {
  std::vector<int> labelled;
  for (std::size_t i = 0; i < ticks.size(); ++i)
    if (!ticks[i].label.empty()) labelled.push_back(static_cast<int>(i));
  for (std::size_t k = 1; k <= labelled.size(); ++k) {
    bool ok = true;
    for (std::size_t j = k; j < labelled.size() && ok; j += k) {
      const int a = labelled[j - k], b = labelled[j];
      ok = std::abs(pos[b] - pos[a]) >= 0.5 * (extent[a] + extent[b]) + gap;
    }
    if (ok) {
      for (std::size_t j = 0; j < labelled.size(); ++j)
        if (j % k != 0) ticks[labelled[j]].label.clear();
      return;
    }
  }
}

void CheckSeries(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& ser = series[s];
    const std::string name = "line plot: series " + std::to_string(s) + (ser.label.empty() ? "" : " ('" + ser.label + "')");
    if (ser.x.size() != ser.y.size()) {
      throw Error(name + " has " + std::to_string(ser.x.size()) + " x values but " + std::to_string(ser.y.size()) +
                  " y values");
    }
    for (std::size_t i = 0; i < ser.x.size(); ++i) {
      if (spec.log_x && std::isfinite(ser.x[i]) && ser.x[i] <= 0)
        throw Error(name + ": x[" + std::to_string(i) + "] = " + Num(ser.x[i]) + " on a log x axis (must be > 0)");
      if (spec.log_y && std::isfinite(ser.y[i]) && ser.y[i] <= 0)
        throw Error(name + ": y[" + std::to_string(i) + "] = " + Num(ser.y[i]) + " on a log y axis (must be > 0)");
    }
  }
}

std::vector<PlotTick> TicksInFrame(const PlotFrame& f, bool x_axis) {
  return x_axis ? AxisTicks(f.x_min, f.x_max, f.log_x) : AxisTicks(f.y_min, f.y_max, f.log_y);
}

int LegendEntries(const std::vector<PlotSeries>& series) {
  int n = 0;
  for (const PlotSeries& s : series) n += !s.label.empty();
  return n;
}

}  // namespace

Rgb PlotColor(int i) {
  static constexpr Rgb kTab10[10] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                     {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                                     {188, 189, 34},  {23, 190, 207}};
  return kTab10[((i % 10) + 10) % 10];
}

double PlotFrame::PixelX(double x) const {
  const double a = Axis(x_min, log_x), b = Axis(x_max, log_x);
  return left + (Axis(x, log_x) - a) / (b - a) * (right - left);
}

double PlotFrame::PixelY(double y) const {
  const double a = Axis(y_min, log_y), b = Axis(y_max, log_y);
  return bottom - (Axis(y, log_y) - a) / (b - a) * (bottom - top);
}

std::vector<PlotTick> AxisTicks(double lo, double hi, bool log) {
  std::vector<PlotTick> ticks;
  if (!(lo < hi) || !std::isfinite(lo) || !std::isfinite(hi) || (log && lo <= 0)) return ticks;
  const double eps = 1e-9;
  if (log) {
    const double decades = std::log10(hi / lo);
    const int k0 = static_cast<int>(std::floor(std::log10(lo))), k1 = static_cast<int>(std::ceil(std::log10(hi)));
    for (int k = k0; k <= k1; ++k) {
      const double base = std::pow(10.0, k);
      for (int m = 1; m <= 9; ++m) {
        const double v = m * base;
        if (v < lo * (1 - eps) || v > hi * (1 + eps)) continue;
        const bool labelled = m == 1 || (decades < 2 && (m == 2 || m == 5)) || (decades < 0.7);
        ticks.push_back({v, labelled ? FormatNumber(v, LogDecimals(v)) : ""});
      }
    }
    return ticks;
  }
  const double raw = (hi - lo) / 6;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw * (1 - eps)) {
      step = m * mag;
      break;
    }
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + eps)));
  for (double v = std::ceil(lo / step - eps) * step; v <= hi + eps * step; v += step) {
    const double snapped = std::abs(v) < 0.5 * step * eps ? 0.0 : v;
    ticks.push_back({snapped, FormatNumber(snapped, decimals)});
  }
  return ticks;
}

PlotFrame LayoutLinePlot(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  CheckSeries(spec, series);
  std::vector<double> xs, ys;
  for (const PlotSeries& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xs.push_back(s.x[i]);
      ys.push_back(s.y[i]);
    }
  }
  PlotFrame f;
  f.log_x = spec.log_x, f.log_y = spec.log_y;
  const Range rx = AxisRange(xs, spec.log_x, spec.x_min, spec.x_max, "x");
  const Range ry = AxisRange(ys, spec.log_y, spec.y_min, spec.y_max, "y");
  f.x_min = rx.lo, f.x_max = rx.hi, f.y_min = ry.lo, f.y_max = ry.hi;

  const int s = std::max(1, spec.font_scale), th = TextHeight(s);
  int ylab_w = 0;
  for (const PlotTick& t : TicksInFrame(f, false)) ylab_w = std::max(ylab_w, TextWidth(t.label, s));
  int last_x_label = 0;
  for (const PlotTick& t : TicksInFrame(f, true))
    if (!t.label.empty()) last_x_label = TextWidth(t.label, s);
  f.top = kPad + (spec.title.empty() ? th / 2 : th + kPad);
  f.left = kPad + (spec.y_label.empty() ? 0 : th + kPad) + ylab_w + kMajorTick + 4;
  f.bottom = spec.height - 1 - (kPad + (spec.x_label.empty() ? 0 : th + kPad) + th + kMajorTick + 4);
  f.right = spec.width - 1 - std::max(2 * kPad, last_x_label / 2 + 4);
  if (f.right - f.left < 40 || f.bottom - f.top < 40) {
    throw Error("line plot: " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                " pixels leave no room for the plotting area at font scale " + std::to_string(s) +
                " (make the image larger or the font smaller)");
  }

  // Legend box: in the requested corner, or the one covering the fewest data points and line samples.
  const int entries = LegendEntries(series);
  if (entries > 0 && spec.legend != LegendPosition::kNone) {
    int label_w = 0;
    for (const PlotSeries& ser : series) label_w = std::max(label_w, TextWidth(ser.label, s));
    const int w = 8 + kSwatch + 6 + label_w + 8, h = entries * (th + 8) + 8;
    auto box = [&](LegendPosition p, int* x0, int* y0) {
      const bool left = p == LegendPosition::kTopLeft || p == LegendPosition::kBottomLeft;
      const bool top = p == LegendPosition::kTopLeft || p == LegendPosition::kTopRight;
      *x0 = left ? f.left + 8 : f.right - 8 - w;
      *y0 = top ? f.top + 8 : f.bottom - 8 - h;
    };
    LegendPosition pos = spec.legend;
    if (pos == LegendPosition::kAuto) {
      int best = std::numeric_limits<int>::max();
      for (LegendPosition p : {LegendPosition::kTopRight, LegendPosition::kTopLeft, LegendPosition::kBottomLeft,
                               LegendPosition::kBottomRight}) {
        int x0, y0, hits = 0;
        box(p, &x0, &y0);
        for (const PlotSeries& ser : series) {
          for (std::size_t i = 0; i < ser.x.size(); ++i) {
            // The point, and samples along the segment to the next point.
            const bool has_next = i + 1 < ser.x.size() && ser.line_width > 0;
            for (int k = 0; k < (has_next ? 10 : 1); ++k) {
              const double t = k / 10.0;
              double x = ser.x[i], y = ser.y[i];
              if (!std::isfinite(x) || !std::isfinite(y)) break;
              double px = f.PixelX(x), py = f.PixelY(y);
              if (k > 0) {
                const double x2 = ser.x[i + 1], y2 = ser.y[i + 1];
                if (!std::isfinite(x2) || !std::isfinite(y2)) break;
                px += t * (f.PixelX(x2) - px), py += t * (f.PixelY(y2) - py);
              }
              const int margin = k == 0 ? 6 : 2;
              hits += (k == 0 ? 10 : 1) * (px >= x0 - margin && px <= x0 + w + margin && py >= y0 - margin &&
                                          py <= y0 + h + margin);
            }
          }
        }
        if (hits < best) best = hits, pos = p;
      }
    }
    int x0, y0;
    box(pos, &x0, &y0);
    f.legend_left = x0, f.legend_top = y0, f.legend_right = x0 + w, f.legend_bottom = y0 + h;
  }
  return f;
}

RgbImage RenderLinePlot(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  const PlotFrame f = LayoutLinePlot(spec, series);
  const int s = std::max(1, spec.font_scale), th = TextHeight(s);
  RgbImage img(spec.width, spec.height);
  std::fill(img.pixels.begin(), img.pixels.end(), uint8_t{255});

  std::vector<PlotTick> xt = TicksInFrame(f, true), yt = TicksInFrame(f, false);
  {
    std::vector<double> pos;
    std::vector<int> extent;
    for (const PlotTick& t : xt) pos.push_back(f.PixelX(t.value)), extent.push_back(TextWidth(t.label, s));
    ThinLabels(xt, pos, extent, 3 * s);
    pos.clear(), extent.clear();
    for (const PlotTick& t : yt) pos.push_back(f.PixelY(t.value)), extent.push_back(th);
    ThinLabels(yt, pos, extent, 2 * s);
  }
  // A decade on a log axis; every tick on a linear one.
  auto major = [](const PlotTick& t, bool log) {
    if (!log) return true;
    const double m = t.value / std::pow(10.0, std::floor(std::log10(t.value) + 1e-9));
    return std::abs(m - 1) < 1e-6;
  };
  if (spec.grid) {
    for (const PlotTick& t : xt) {
      if (!major(t, f.log_x) && t.label.empty()) continue;
      const int x = static_cast<int>(std::lround(f.PixelX(t.value)));
      for (int y = f.top + 1; y < f.bottom; ++y) SetPixel(img, x, y, kGrid);
    }
    for (const PlotTick& t : yt) {
      if (!major(t, f.log_y) && t.label.empty()) continue;
      const int y = static_cast<int>(std::lround(f.PixelY(t.value)));
      for (int x = f.left + 1; x < f.right; ++x) SetPixel(img, x, y, kGrid);
    }
  }

  // Lines, clipped to the plotting area, then markers on top.
  const int marker_r = 2 + s;
  for (const PlotSeries& ser : series) {
    if (ser.line_width <= 0) continue;
    for (std::size_t i = 0; i + 1 < ser.x.size(); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i]) || !std::isfinite(ser.x[i + 1]) ||
          !std::isfinite(ser.y[i + 1]))
        continue;
      double x0 = f.PixelX(ser.x[i]), y0 = f.PixelY(ser.y[i]), x1 = f.PixelX(ser.x[i + 1]), y1 = f.PixelY(ser.y[i + 1]);
      if (ClipSegment(x0, y0, x1, y1, f.left, f.top, f.right, f.bottom)) DrawLine(img, x0, y0, x1, y1, ser.line_width, ser.color);
    }
  }
  for (const PlotSeries& ser : series) {
    for (std::size_t i = 0; i < ser.x.size(); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) continue;
      const double px = f.PixelX(ser.x[i]), py = f.PixelY(ser.y[i]);
      if (px < f.left - 0.5 || px > f.right + 0.5 || py < f.top - 0.5 || py > f.bottom + 0.5) continue;
      DrawMarker(img, static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py)), ser.marker, marker_r, ser.color);
    }
  }

  // Frame, ticks, tick labels.
  StrokeRect(img, f.left, f.top, f.right, f.bottom, kAxis);
  for (const PlotTick& t : xt) {
    const int x = static_cast<int>(std::lround(f.PixelX(t.value)));
    const int len = major(t, f.log_x) || !t.label.empty() ? kMajorTick : kMinorTick;
    for (int d = 1; d <= len; ++d) SetPixel(img, x, f.bottom + d, kAxis);
    if (!t.label.empty()) DrawText(img, x - TextWidth(t.label, s) / 2, f.bottom + kMajorTick + 4, t.label, kText, s);
  }
  for (const PlotTick& t : yt) {
    const int y = static_cast<int>(std::lround(f.PixelY(t.value)));
    const int len = major(t, f.log_y) || !t.label.empty() ? kMajorTick : kMinorTick;
    for (int d = 1; d <= len; ++d) SetPixel(img, f.left - d, y, kAxis);
    if (!t.label.empty()) DrawText(img, f.left - kMajorTick - 4 - TextWidth(t.label, s), y - th / 2, t.label, kText, s);
  }

  // Title, axis labels: centred on the plotting area, smaller (down to scale 1) when too long, and
  // then centred on the image if still too wide for the area.
  auto place = [&](const std::string& text, int centre, int room, int full, int* scale) {
    *scale = s;
    while (*scale > 1 && TextWidth(text, *scale) > full) --*scale;
    const int w = TextWidth(text, *scale);
    return w <= room ? centre - w / 2 : std::max(0, (full + 2 * kPad - w) / 2);
  };
  const int cx = (f.left + f.right) / 2, cy = (f.top + f.bottom) / 2;
  int ts = s;
  if (!spec.title.empty()) {
    const int x = place(spec.title, cx, f.right - f.left, spec.width - 2 * kPad, &ts);
    DrawText(img, x, kPad + (th - TextHeight(ts)) / 2, spec.title, kText, ts);
  }
  if (!spec.x_label.empty()) {
    const int x = place(spec.x_label, cx, f.right - f.left, spec.width - 2 * kPad, &ts);
    DrawText(img, x, spec.height - kPad - th + (th - TextHeight(ts)) / 2, spec.x_label, kText, ts);
  }
  if (!spec.y_label.empty()) {
    const int room = f.bottom - f.top;
    ts = s;
    while (ts > 1 && TextWidth(spec.y_label, ts) > room) --ts;
    DrawText(img, kPad + (th - TextHeight(ts)) / 2, cy - TextWidth(spec.y_label, ts) / 2, spec.y_label, kText, ts,
             TextDirection::kUp);
  }

  // Legend.
  if (f.legend_left >= 0) {
    FillRect(img, f.legend_left, f.legend_top, f.legend_right, f.legend_bottom, kWhite);
    StrokeRect(img, f.legend_left, f.legend_top, f.legend_right, f.legend_bottom, kLegendBorder);
    int y = f.legend_top + 8;
    for (const PlotSeries& ser : series) {
      if (ser.label.empty()) continue;
      const int mid = y + th / 2, x0 = f.legend_left + 8;
      if (ser.line_width > 0) DrawLine(img, x0, mid, x0 + kSwatch, mid, ser.line_width, ser.color);
      DrawMarker(img, x0 + kSwatch / 2, mid, ser.marker, marker_r, ser.color);
      DrawText(img, x0 + kSwatch + 6, y, ser.label, kText, s);
      y += th + 8;
    }
  }
  return img;
}

void WriteLinePlot(const std::string& png_path, const PlotSpec& spec, const std::vector<PlotSeries>& series) {
  WritePng(png_path, RenderLinePlot(spec, series));
}

}  // namespace lcagent
