// DBSCAN in polar coordinates with a range-dependent neighbourhood (the paper's segmentation,
// Sec. III: "DBSCAN algorithm in polar coordinates").
//
// Two points are neighbours when their separation, split into a radial part (along the line of
// sight from the scanner) and a tangential part (across it), lies inside an ellipse whose
// semi-axes grow with range: the tangential one with the scanner's angular step (beams fan out),
// the radial one slowly (grazing surfaces have long range jumps between adjacent beams). Points
// of two scanners are compared in the frame of the scanner with the smaller id, so the relation
// is symmetric and the result does not depend on the point order beyond DBSCAN's usual
// border-point rule (border points join the first cluster that reaches them, in index order).
#pragma once

#include <string>
#include <vector>

#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::tracker {

class OptionVisitor;  // option_fields.h

struct DbscanOptions {
  double radial_eps = 1.0;          ///< m, radial semi-axis at range 0
  double radial_eps_per_m = 0.005;  ///< m per m of range added to the radial semi-axis
  double tangential_eps = 0.5;      ///< m, minimum tangential semi-axis
  double tangential_eps_rad = 0.015;///< rad; tangential semi-axis >= range * this (~3 beam steps)
  int min_points = 2;               ///< neighbours (incl. the point) that make a core point

  /// Empty if valid, else "field: message; ...".
  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)

  double RadialEps(double range) const { return radial_eps + radial_eps_per_m * range; }
  double TangentialEps(double range) const;
};

/// Label per point: cluster index 0..K-1 (numbered in order of their first core point), or -1
/// for noise. Points are in the vehicle frame (p_vehicle); `sensors` gives the scanner origins
/// (an id not listed uses the vehicle origin). The result is exactly the brute-force DBSCAN over
/// PolarNeighbours: core points have >= min_points neighbours (themselves included), clusters are
/// the connected components of the core points, a border point joins the lowest-numbered
/// cluster among its core neighbours. Non-finite points are noise unless min_points is 1.
/// Cost: a sort plus a grid of cells so small that the points of a cell are mutual neighbours,
/// so a dense cell makes its points core at once and joins its neighbours as a whole — about
/// O(n log n) even with all points on one object. Throws std::invalid_argument on invalid options.
std::vector<int> PolarDbscan(const std::vector<ScanPoint>& points,
                             const std::vector<SensorInfo>& sensors, const DbscanOptions& options);

/// The neighbourhood test PolarDbscan uses (exposed for tests).
bool PolarNeighbours(const ScanPoint& a, const ScanPoint& b, const std::vector<SensorInfo>& sensors,
                     const DbscanOptions& options);

}  // namespace shapetrack::tracker
