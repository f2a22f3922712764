// Shape scores of one estimate against the exact truth outline (all inputs in one frame,
// normally the world frame). Polygon clipping is Boost.Geometry's.
#pragma once

#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::eval {

/// Area of a simple polygon (any orientation), m^2.
double PolygonArea(const tracker::Polygon& polygon);

/// Convex hull (CCW, not closed) of a point set; fewer than 3 distinct points give them back.
tracker::Polygon ConvexHull(const std::vector<tracker::Vec2>& points);

struct HullScore {
  double iou = 0.0;          ///< area(H ∩ T) / area(H ∪ T)
  double coverage = 0.0;     ///< area(H ∩ T) / area(T): share of the truth inside the hull
  double excess_area = 0.0;  ///< area(H \ T), m^2: hull area outside the truth
  double hull_area = 0.0;
  double truth_area = 0.0;
};

/// Scores an estimated hull H against the truth polygon T (T may be concave). A hull with fewer
/// than 3 vertices has zero area (IoU = coverage = 0). Throws std::invalid_argument if T has
/// zero area.
HullScore ScoreHull(const tracker::Polygon& truth, const tracker::Polygon& hull);

struct CellScoreOptions {
  double occupied_threshold = 0.5;  ///< a cell is occupied when P(m) > threshold
  int tolerance_cells = 1;          ///< Chebyshev neighbourhood that still counts as a hit
  /// Problems as "key.path: message; ..." (empty if valid), collected with tracker::OptionErrors
  /// (tracker/core/validation.h), like every options struct.
  std::string Validate() const;
};

struct CellScore {
  double precision = 0.0;  ///< occupied cells on/inside the truth (within tolerance) / occupied
  double recall = 0.0;     ///< truth outline cells with an occupied cell within tolerance / outline
  int occupied = 0;        ///< occupied cell count
  int outline = 0;         ///< cells the truth outline passes through
  /// Recall over the seen outline cells only: those with a seen point (a true hit point of some
  /// scan) in a cell within tolerance; NaN if none was seen or no seen points were given.
  double recall_seen = 0.0;
  int outline_seen = 0;    ///< seen outline cells
};

/// Scores an occupancy grid against the truth rasterized on the grid's own lattice.
/// `frame_T_grid` is the pose of cell (0,0)'s lower-left corner in the frame of `truth`.
/// Outline cells are the lattice cells whose square meets the truth boundary (also outside the
/// grid's extent: those can never be recalled). Precision is NaN when no cell is occupied.
/// `seen_points` (frame of `truth`): the true hit points of the object's returns, for recall_seen.
CellScore ScoreGridCells(const tracker::GridShape& grid, const tracker::Pose2& frame_T_grid,
                         const tracker::Polygon& truth, const CellScoreOptions& options = {},
                         const std::vector<tracker::Vec2>& seen_points = {});

/// The four corners of `box`, counter-clockwise.
tracker::Polygon BoxPolygon(const tracker::OrientedBox& box);

/// The bounding box of a polygon along its own frame's x axis (the truth's box in the object
/// frame: what a box fitted to the whole object would be).
tracker::OrientedBox AxisBox(const tracker::Polygon& polygon);

/// IoU of `box` with `truth_box` (both in one frame); 0 if either has no area.
double BoxIou(const tracker::OrientedBox& truth_box, const tracker::OrientedBox& box);

}  // namespace shapetrack::eval
