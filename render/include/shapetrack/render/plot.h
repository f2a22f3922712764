// Charts for reports, drawn with the Canvas: line plots (e.g. speed over time like the paper's
// Fig. 8) and box plots (Monte-Carlo metric distributions), with real axes, ticks, labels and
// a legend.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "shapetrack/render/canvas.h"

namespace shapetrack::render {

struct Series {
  std::string name;
  std::vector<double> x, y;  ///< same length; NaN breaks the line
  Color color;
  double width = 2.0;
  bool dashed = false;
  bool markers = false;  ///< a dot at every sample
  /// Optional band around the line (e.g. a 95 % CI), the same length as x: drawn translucent in
  /// the series' colour between band_low and band_high wherever both are finite.
  std::vector<double> band_low, band_high;
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::optional<double> y_min, y_max;  ///< fixed y range; auto (with 5% padding) if unset
  /// The legend right of the plot area instead of inside its top-right corner (many or long
  /// series names: the sweep report), so it covers no line.
  bool legend_outside = false;
};

struct BoxGroup {
  std::string name;
  std::vector<double> values;  ///< NaN values are ignored
  Color color;
};

struct BoxPlot {
  std::string title, y_label;
  std::vector<BoxGroup> groups;
  bool zero_line = false;  ///< draw y = 0 (paired differences)
};

/// Tukey box: quartiles (linear interpolation), whiskers at the furthest values within 1.5 IQR.
struct BoxStats {
  double q1 = 0, median = 0, q3 = 0, whisker_low = 0, whisker_high = 0;
  std::vector<double> outliers;
  int n = 0;
};
BoxStats ComputeBoxStats(std::vector<double> values);

/// About `target` round tick values (1, 2, 5 x 10^k steps) covering [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
/// A tick label: as few decimals as the step needs.
std::string TickLabel(double value, double step);

/// Resizes `canvas` to width x height and draws the chart.
Image RenderLinePlot(Canvas& canvas, const LinePlot& plot, int width, int height);
Image RenderBoxPlot(Canvas& canvas, const BoxPlot& plot, int width, int height);

}  // namespace shapetrack::render
