#include "shapetrack/render/plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shapetrack/io/files.h"

namespace shapetrack::render {

namespace {
const Color kInk = Color::Rgb(30, 30, 30);
const Color kAxis = Color::Rgb(90, 90, 90);
const Color kPlotGridLine = Color::Rgb(225, 225, 225);
const Color kWhite = Color::Rgb(255, 255, 255);
using tracker::kPi;

struct Frame {  // plot area in pixels and data ranges
  double left, top, right, bottom;
  double x0, x1, y0, y1;
  Vec2 Map(double x, double y) const {
    return Vec2(left + (x - x0) / (x1 - x0) * (right - left), bottom - (y - y0) / (y1 - y0) * (bottom - top));
  }
};

void Expand(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (hi - lo < 1e-12) {
    const double pad = std::max(std::abs(lo) * 0.1, 0.5);
    lo -= pad;
    hi += pad;
  }
}

void PrepareCanvas(Canvas& canvas, int width, int height) {
  if (canvas.width() != width || canvas.height() != height) canvas.Resize(width, height);
  canvas.Clear(kWhite);
}

// Axes, grid lines, tick labels, axis labels and title. Returns the tick steps used.
void DrawAxes(Canvas& canvas, const Frame& f, const std::vector<double>& xt, const std::vector<double>& yt,
              const std::string& title, const std::string& x_label, const std::string& y_label, bool x_numeric) {
  TextStyle ts;
  ts.size = 13;
  ts.color = kInk;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double y : yt) {
    const Vec2 p = f.Map(f.x0, y);
    canvas.StrokeLine({f.left, p.y()}, {f.right, p.y()}, 1.0, kPlotGridLine);
    canvas.StrokeLine({f.left - 5, p.y()}, {f.left, p.y()}, 1.2, kAxis);
    ts.halign = HAlign::kRight;
    ts.valign = VAlign::kMiddle;
    canvas.Text(f.left - 8, p.y(), TickLabel(y, ystep), ts);
  }
  if (x_numeric) {
    const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    for (double x : xt) {
      const Vec2 p = f.Map(x, f.y0);
      canvas.StrokeLine({p.x(), f.top}, {p.x(), f.bottom}, 1.0, kPlotGridLine);
      canvas.StrokeLine({p.x(), f.bottom}, {p.x(), f.bottom + 5}, 1.2, kAxis);
      ts.halign = HAlign::kCenter;
      ts.valign = VAlign::kTop;
      canvas.Text(p.x(), f.bottom + 8, TickLabel(x, xstep), ts);
    }
  }
  canvas.StrokePolyline({{f.left, f.top}, {f.left, f.bottom}, {f.right, f.bottom}}, 1.4, kAxis);
  ts.size = 14;
  ts.halign = HAlign::kCenter;
  ts.valign = VAlign::kBottom;
  if (!x_label.empty()) canvas.Text((f.left + f.right) / 2, canvas.height() - 6, x_label, ts);
  if (!y_label.empty()) {
    TextStyle ys = ts;
    ys.angle = kPi / 2;
    ys.valign = VAlign::kTop;
    canvas.Text(8, (f.top + f.bottom) / 2, y_label, ys);
  }
  if (!title.empty()) {
    TextStyle t = ts;
    t.size = 16;
    t.bold = true;
    t.valign = VAlign::kTop;
    canvas.Text((f.left + f.right) / 2, 8, title, t);
  }
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = q * (sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double frac = pos - i;
  return i + 1 < sorted.size() ? sorted[i] * (1 - frac) + sorted[i + 1] * frac : sorted[i];
}
}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  Expand(lo, hi);
  const double raw = (hi - lo) / std::max(target, 2);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return ticks;
}

std::string TickLabel(double value, double step) {
  int decimals = 0;
  while (decimals < 6 && std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6)
    ++decimals;
  return io::FormatFixed(value, decimals);
}

BoxStats ComputeBoxStats(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  std::sort(values.begin(), values.end());
  BoxStats b;
  b.n = static_cast<int>(values.size());
  if (values.empty()) return b;
  b.q1 = Quantile(values, 0.25);
  b.median = Quantile(values, 0.5);
  b.q3 = Quantile(values, 0.75);
  const double iqr = b.q3 - b.q1;
  const double lo_fence = b.q1 - 1.5 * iqr, hi_fence = b.q3 + 1.5 * iqr;
  b.whisker_low = b.q1;
  b.whisker_high = b.q3;
  for (double v : values) {
    if (v < lo_fence || v > hi_fence) {
      b.outliers.push_back(v);
      continue;
    }
    b.whisker_low = std::min(b.whisker_low, v);
    b.whisker_high = std::max(b.whisker_high, v);
  }
  return b;
}

Image RenderLinePlot(Canvas& canvas, const LinePlot& plot, int width, int height) {
  PrepareCanvas(canvas, width, height);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : plot.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]); x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]); y1 = std::max(y1, s.y[i]);
      if (i < s.band_low.size() && i < s.band_high.size() && std::isfinite(s.band_low[i]) &&
          std::isfinite(s.band_high[i]))
        y0 = std::min(y0, s.band_low[i]), y1 = std::max(y1, s.band_high[i]);
    }
  Expand(x0, x1);
  Expand(y0, y1);
  const double pad = (y1 - y0) * 0.05;
  y0 = plot.y_min.value_or(y0 - pad);
  y1 = plot.y_max.value_or(y1 + pad);
  Expand(y0, y1);
  const auto yt = NiceTicks(y0, y1, std::max(3, height / 60));
  const auto xt = NiceTicks(x0, x1, std::max(3, width / 110));
  // Snap the y range to the ticks when automatic, so the frame ends on a labelled value.
  if (!plot.y_min && !yt.empty()) y0 = std::min(y0, yt.front());
  if (!plot.y_max && !yt.empty()) y1 = std::max(y1, yt.back());
  double label_w = 0;
  for (double y : yt) label_w = std::max(label_w, canvas.TextWidth(TickLabel(y, yt.size() > 1 ? yt[1] - yt[0] : 1), 13));
  double legend_w = 0;
  for (const Series& s : plot.series) legend_w = std::max(legend_w, canvas.TextWidth(s.name, 13));
  const double right = plot.legend_outside && !plot.series.empty() ? width - 16.0 - legend_w - 60.0 : width - 16.0;
  Frame f{34 + label_w, plot.title.empty() ? 14.0 : 34.0, std::max(right, 34 + label_w + 100.0), height - 46.0,
          x0, x1, y0, y1};
  DrawAxes(canvas, f, xt, yt, plot.title, plot.x_label, plot.y_label, true);
  // Bands first, under every line: one translucent quad per segment with both ends finite,
  // clamped to the y range.
  for (const Series& s : plot.series) {
    const std::size_t n = std::min({s.x.size(), s.band_low.size(), s.band_high.size()});
    auto ok = [&](std::size_t i) {
      return std::isfinite(s.x[i]) && std::isfinite(s.band_low[i]) && std::isfinite(s.band_high[i]);
    };
    auto at = [&](std::size_t i, double y) { return f.Map(s.x[i], std::clamp(y, y0, y1)); };
    for (std::size_t i = 0; i + 1 < n; ++i)
      if (ok(i) && ok(i + 1))
        canvas.FillPolygon({at(i, s.band_low[i]), at(i + 1, s.band_low[i + 1]), at(i + 1, s.band_high[i + 1]),
                            at(i, s.band_high[i])},
                           s.color.WithAlpha(0.18f));
  }
  // Series, clipped to the plot area by dropping points outside the y range.
  for (const Series& s : plot.series) {
    std::vector<Vec2> run;
    auto flush = [&] {
      if (run.size() >= 2) canvas.StrokePolyline(run, s.width, s.color, false, s.dashed ? 7.0 : 0.0);
      else if (run.size() == 1) canvas.FillCircle(run[0], s.width, s.color);
      run.clear();
    };
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || s.y[i] < y0 || s.y[i] > y1) {
        flush();
        continue;
      }
      run.push_back(f.Map(s.x[i], s.y[i]));
      if (s.markers) canvas.FillCircle(run.back(), s.width + 1.0, s.color);
    }
    flush();
  }
  // Legend, top right inside the plot area.
  if (!plot.series.empty()) {
    double w = 0;
    for (const Series& s : plot.series) w = std::max(w, canvas.TextWidth(s.name, 13));
    const double row = 19, bx1 = plot.legend_outside ? width - 8.0 : f.right - 6, bx0 = bx1 - w - 50, by0 = f.top + 6;
    const double by1 = by0 + row * plot.series.size() + 8;
    canvas.FillRect(bx0, by0, bx1, by1, Color::Rgb(255, 255, 255, 0.9f));
    canvas.StrokePolyline({{bx0, by0}, {bx1, by0}, {bx1, by1}, {bx0, by1}}, 1.0, Color::Rgb(180, 180, 180), true);
    TextStyle ts;
    ts.size = 13;
    ts.color = kInk;
    ts.valign = VAlign::kMiddle;
    for (std::size_t i = 0; i < plot.series.size(); ++i) {
      const Series& s = plot.series[i];
      const double cy = by0 + 4 + row * (i + 0.5);
      canvas.StrokePolyline({{bx0 + 8, cy}, {bx0 + 36, cy}}, s.width, s.color, false, s.dashed ? 5.0 : 0.0);
      canvas.Text(bx0 + 42, cy, s.name, ts);
    }
  }
  return canvas.Read();
}

Image RenderBoxPlot(Canvas& canvas, const BoxPlot& plot, int width, int height) {
  PrepareCanvas(canvas, width, height);
  std::vector<BoxStats> stats;
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  for (const BoxGroup& g : plot.groups) {
    stats.push_back(ComputeBoxStats(g.values));
    const BoxStats& b = stats.back();
    if (b.n == 0) continue;
    y0 = std::min({y0, b.whisker_low, b.outliers.empty() ? b.whisker_low : *std::min_element(b.outliers.begin(), b.outliers.end())});
    y1 = std::max({y1, b.whisker_high, b.outliers.empty() ? b.whisker_high : *std::max_element(b.outliers.begin(), b.outliers.end())});
  }
  if (plot.zero_line) {
    y0 = std::min(y0, 0.0);
    y1 = std::max(y1, 0.0);
  }
  Expand(y0, y1);
  const double pad = (y1 - y0) * 0.06;
  y0 -= pad;
  y1 += pad;
  const auto yt = NiceTicks(y0, y1, std::max(3, height / 60));
  if (!yt.empty()) y0 = std::min(y0, yt.front()), y1 = std::max(y1, yt.back());
  double label_w = 0;
  for (double y : yt) label_w = std::max(label_w, canvas.TextWidth(TickLabel(y, yt.size() > 1 ? yt[1] - yt[0] : 1), 13));
  const double n = std::max<std::size_t>(plot.groups.size(), 1);
  Frame f{34 + label_w, plot.title.empty() ? 14.0 : 34.0, width - 16.0, height - 46.0, -0.5, n - 0.5, y0, y1};
  DrawAxes(canvas, f, {}, yt, plot.title, "", plot.y_label, false);
  if (plot.zero_line) canvas.StrokeLine(f.Map(-0.5, 0), f.Map(n - 0.5, 0), 1.2, kAxis.WithAlpha(0.8f));
  const double half = std::min(40.0, (f.right - f.left) / n * 0.3);
  TextStyle ts;
  ts.size = 13;
  ts.color = kInk;
  ts.halign = HAlign::kCenter;
  ts.valign = VAlign::kTop;
  for (std::size_t i = 0; i < plot.groups.size(); ++i) {
    const BoxStats& b = stats[i];
    const Color& c = plot.groups[i].color;
    const double cx = f.Map(static_cast<double>(i), 0).x();
    canvas.Text(cx, f.bottom + 8, plot.groups[i].name + " (n=" + std::to_string(b.n) + ")", ts);
    if (b.n == 0) continue;
    const double yq1 = f.Map(0, b.q1).y(), yq3 = f.Map(0, b.q3).y(), ym = f.Map(0, b.median).y();
    const double ylo = f.Map(0, b.whisker_low).y(), yhi = f.Map(0, b.whisker_high).y();
    canvas.StrokeLine({cx, yq1}, {cx, ylo}, 1.4, kInk);
    canvas.StrokeLine({cx, yq3}, {cx, yhi}, 1.4, kInk);
    canvas.StrokeLine({cx - half / 2, ylo}, {cx + half / 2, ylo}, 1.4, kInk);
    canvas.StrokeLine({cx - half / 2, yhi}, {cx + half / 2, yhi}, 1.4, kInk);
    canvas.FillRect(cx - half, std::min(yq1, yq3), cx + half, std::max(yq1, yq3) + 0.01, c.WithAlpha(0.35f));
    canvas.StrokePolyline({{cx - half, yq1}, {cx + half, yq1}, {cx + half, yq3}, {cx - half, yq3}}, 1.4, c, true);
    canvas.StrokeLine({cx - half, ym}, {cx + half, ym}, 2.6, kInk);
    for (double o : b.outliers) canvas.StrokeCircle(f.Map(static_cast<double>(i), o), 3.0, 1.2, c);
  }
  return canvas.Read();
}

}  // namespace shapetrack::render
