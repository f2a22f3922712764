// Shape scores of one estimate against the exact truth outline (all inputs in one frame,
// normally the world frame). Polygon clipping is Boost.Geometry's.
#pragma once

#include <vector>

#include "shapetrack/eval/metrics.h"
#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/grid/shape_map.h"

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
  [[nodiscard]] std::string Validate() const;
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

/// `box_b` (frame b) in frame a.
tracker::OrientedBox TransformBox(const tracker::Pose2& a_T_b, tracker::OrientedBox box_b);

/// Mean of `values`; NaN if there are none (e.g. hull_iou_mean over a pair's estimates).
double MeanOrNan(const std::vector<double>& values);

/// The final shape of one (tracker, object) pair, which the run scores: its last estimate that had
/// points, posed with the true ego and object poses at that estimate's time.
struct FinalShape {
  const tracker::TrackEstimate* estimate = nullptr;  ///< nullptr: the pair never had points
  tracker::Pose2 world_T_vehicle;
  tracker::Pose2 world_T_object;
};

/// Shape metrics of a pair's final shape against the truth outline `object_polygon` (object
/// frame), all in the world frame:
///   hull_iou, hull_coverage, hull_excess_area (ScoreHull; a hull with >= 3 vertices),
///   box_iou (BoxIou against AxisBox(object_polygon); a box with area),
///   cell_precision, cell_recall, cell_recall_seen (ScoreGridCells; a grid with a cell size;
///   `seen_object` = the true hit points in the object frame).
/// A metric is NaN when the estimate has no such shape; all are NaN without an estimate.
MetricMap FinalShapeMetrics(const FinalShape& final_shape, const tracker::Polygon& object_polygon,
                            const std::vector<tracker::Vec2>& seen_object,
                            const CellScoreOptions& cell_options);

/// The mapping ceiling of one target (docs/accuracy.md), from its shadow map's shapes after the
/// last scan with returns (`last`, object frame; nullptr if it never had returns):
///   map_ceiling_iou (0 for a hull with < 3 vertices), map_ceiling_box_iou (0 without cells),
///   map_ceiling_cell_precision, map_ceiling_cell_recall_seen (a grid with cells),
///   map_ceiling_iou_mean = iou_sum / iou_scans over the scans with returns.
/// A metric is NaN when there is nothing to score.
MetricMap MapCeilingMetrics(const tracker::MapShape* last, double iou_sum, int iou_scans,
                            const tracker::Polygon& object_polygon,
                            const std::vector<tracker::Vec2>& seen_object,
                            const CellScoreOptions& cell_options);

}  // namespace shapetrack::eval
