// Hull IoU / coverage / excess and grid cell precision / recall on hand-made shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "shapetrack/eval/shape_metrics.h"

namespace st = shapetrack::tracker;
namespace ev = shapetrack::eval;

namespace {
st::Polygon Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}
}  // namespace

TEST(ShapeMetrics, AreaBothOrientations) {
  EXPECT_NEAR(ev::PolygonArea(Rect(0, 0, 4, 2)), 8.0, 1e-12);
  st::Polygon cw = Rect(0, 0, 4, 2);
  std::reverse(cw.begin(), cw.end());
  EXPECT_NEAR(ev::PolygonArea(cw), 8.0, 1e-12);
  EXPECT_EQ(ev::PolygonArea({{0, 0}, {1, 1}}), 0.0);
}

TEST(ShapeMetrics, HullIdenticalIsPerfect) {
  const ev::HullScore s = ev::ScoreHull(Rect(0, 0, 4, 2), Rect(0, 0, 4, 2));
  EXPECT_NEAR(s.iou, 1.0, 1e-12);
  EXPECT_NEAR(s.coverage, 1.0, 1e-12);
  EXPECT_NEAR(s.excess_area, 0.0, 1e-12);
}

TEST(ShapeMetrics, HullShiftedHalf) {
  // Truth 4x2, hull shifted by 2 m: intersection 4, union 12.
  const ev::HullScore s = ev::ScoreHull(Rect(0, 0, 4, 2), Rect(2, 0, 6, 2));
  EXPECT_NEAR(s.iou, 4.0 / 12.0, 1e-12);
  EXPECT_NEAR(s.coverage, 0.5, 1e-12);
  EXPECT_NEAR(s.excess_area, 4.0, 1e-12);
}

TEST(ShapeMetrics, HullInsideConcaveTruth) {
  // L-shaped truth (area 3); hull = the lower 2x1 bar, fully inside.
  const st::Polygon l{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const ev::HullScore s = ev::ScoreHull(l, Rect(0, 0, 2, 1));
  EXPECT_NEAR(s.truth_area, 3.0, 1e-12);
  EXPECT_NEAR(s.coverage, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.iou, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.excess_area, 0.0, 1e-12);
  // The truth's convex hull covers all of it but has 1 m^2 excess over the notch.
  const ev::HullScore h = ev::ScoreHull(l, ev::ConvexHull({l.begin(), l.end()}));
  EXPECT_NEAR(h.coverage, 1.0, 1e-12);
  EXPECT_NEAR(h.excess_area, 0.5, 1e-12);  // the hull cuts the notch diagonally
}

TEST(ShapeMetrics, DegenerateHullScoresZero) {
  const ev::HullScore s = ev::ScoreHull(Rect(0, 0, 1, 1), {{0, 0}, {1, 0}});
  EXPECT_EQ(s.iou, 0.0);
  EXPECT_EQ(s.coverage, 0.0);
  EXPECT_THROW(ev::ScoreHull({{0, 0}, {1, 0}}, Rect(0, 0, 1, 1)), std::invalid_argument);
}

TEST(ShapeMetrics, SliverHullAcrossTheTruthEdgeHasIouInUnitRange) {
  // Found in pedestrian-crossing Monte-Carlo (kf hull of three nearly collinear returns): Boost
  // returned an intersection area of ~0.2 m^2 for a 1.7e-13 m^2 hull, an IoU of 1.5e12.
  const st::Polygon hull = {{46.561517328292602, -3.0999980511284249},
                             {46.459743033582733, -3.2755694930133048},
                             {46.510630180939089, -3.1877837720716893}};
  const st::Polygon truth = {{46.55, -3.1}, {47.05, -3.1}, {47.05, -2.6}, {46.55, -2.6}};
  const ev::HullScore s = ev::ScoreHull(truth, hull);
  EXPECT_GE(s.iou, 0.0);
  EXPECT_LT(s.iou, 1e-9);
  EXPECT_LE(s.coverage, 1e-9);
  EXPECT_GE(s.excess_area, 0.0);
}

TEST(ShapeMetrics, ConvexHullOfPointsIsCcw) {
  const st::Polygon h = ev::ConvexHull({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}, {1, 1}});
  ASSERT_EQ(h.size(), 4u);
  double signed_area = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    signed_area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_GT(signed_area, 0.0);
}

namespace {
// A 10x10 grid of 0.1 m cells placed with its corner at `corner` (frame = grid axes rotated).
st::GridShape EmptyGrid() {
  st::GridShape g;
  g.cell_size = 0.1;
  g.width = 10;
  g.height = 10;
  g.probability.assign(100, 0.5f);
  return g;
}
void Set(st::GridShape& g, int ix, int iy, float p) { g.probability[iy * g.width + ix] = p; }
}  // namespace

TEST(CellMetrics, PerfectOutlineGivesFullPrecisionAndRecall) {
  // Truth square [0.25, 0.75]^2 in grid coordinates: its outline meets cells 2..7 on the ring.
  st::GridShape g = EmptyGrid();
  for (int i = 2; i <= 7; ++i) {
    Set(g, i, 2, 0.9f);
    Set(g, i, 7, 0.9f);
    Set(g, 2, i, 0.9f);
    Set(g, 7, i, 0.9f);
  }
  ev::CellScoreOptions opt;
  opt.tolerance_cells = 0;
  const ev::CellScore s = ev::ScoreGridCells(g, st::Pose2{}, Rect(0.25, 0.25, 0.75, 0.75), opt);
  EXPECT_EQ(s.outline, 20);
  EXPECT_EQ(s.occupied, 20);
  EXPECT_NEAR(s.precision, 1.0, 1e-12);
  EXPECT_NEAR(s.recall, 1.0, 1e-12);
}

TEST(CellMetrics, HalfSeenAndFalseCells) {
  st::GridShape g = EmptyGrid();
  for (int i = 2; i <= 7; ++i) Set(g, i, 2, 0.9f);  // only the bottom side seen: 6 of 20 cells
  Set(g, 9, 9, 0.95f);                              // a false cell far from the truth
  Set(g, 0, 9, 0.4f);                               // free-ish: not occupied
  ev::CellScoreOptions opt;
  opt.tolerance_cells = 0;
  const ev::CellScore s = ev::ScoreGridCells(g, st::Pose2{}, Rect(0.25, 0.25, 0.75, 0.75), opt);
  EXPECT_EQ(s.occupied, 7);
  EXPECT_NEAR(s.precision, 6.0 / 7.0, 1e-12);
  EXPECT_NEAR(s.recall, 6.0 / 20.0, 1e-12);
}

TEST(CellMetrics, ToleranceAndPoseAreApplied) {
  // Grid corner at (10, 5) rotated 90 deg: grid x axis = frame y axis.
  st::GridShape g = EmptyGrid();
  for (int i = 2; i <= 7; ++i) Set(g, i, 1, 0.9f);  // one cell off the bottom side
  const st::Pose2 frame_T_grid{10.0, 5.0, M_PI / 2};
  st::Polygon truth;
  for (const auto& p : Rect(0.25, 0.25, 0.75, 0.75)) truth.push_back(frame_T_grid * p);
  ev::CellScoreOptions strict;
  strict.tolerance_cells = 0;
  EXPECT_NEAR(ev::ScoreGridCells(g, frame_T_grid, truth, strict).precision, 0.0, 1e-12);
  const ev::CellScore tol = ev::ScoreGridCells(g, frame_T_grid, truth, {});
  EXPECT_NEAR(tol.precision, 1.0, 1e-12);
  EXPECT_NEAR(tol.recall, 6.0 / 20.0, 1e-12);  // (2..7, 2) within one cell; corners' neighbours too
}

TEST(CellMetrics, OutlineOutsideGridCannotBeRecalled) {
  st::GridShape g = EmptyGrid();
  for (int i = 0; i < 10; ++i) Set(g, i, 5, 0.9f);
  // Truth from y in [0.55, 0.65] and x in [0.05, 2.0]: most of it beyond the grid's extent.
  ev::CellScoreOptions opt;
  opt.tolerance_cells = 0;
  const ev::CellScore s = ev::ScoreGridCells(g, st::Pose2{}, Rect(0.05, 0.52, 2.0, 0.58), opt);
  EXPECT_EQ(s.occupied, 10);
  EXPECT_NEAR(s.precision, 1.0, 1e-12);
  EXPECT_GT(s.outline, 20);  // cells 0..19 along x all meet the outline
  EXPECT_LT(s.recall, 0.6);
}

TEST(CellMetrics, NoOccupiedCellIsNan) {
  const ev::CellScore s = ev::ScoreGridCells(EmptyGrid(), st::Pose2{}, Rect(0.25, 0.25, 0.75, 0.75));
  EXPECT_TRUE(std::isnan(s.precision));
  EXPECT_EQ(s.recall, 0.0);
}

// The run's final-shape metrics: poses applied, every key present, NaN where there is no shape.
TEST(ShapeMetrics, FinalShapeMetricsScoresThePosedEstimate) {
  const st::Polygon car = Rect(-1, -0.5, 3, 0.5);  // object frame
  const std::vector<std::string> keys = {"hull_iou",       "hull_coverage", "hull_excess_area", "box_iou",
                                         "cell_precision", "cell_recall",   "cell_recall_seen"};
  const ev::MetricMap none = ev::FinalShapeMetrics(ev::FinalShape{}, car, {}, {});
  ASSERT_EQ(none.size(), keys.size());
  for (const std::string& k : keys) EXPECT_TRUE(std::isnan(none.at(k))) << k;

  // The object 10 m ahead of the ego turned by 90 deg; the estimate in the vehicle frame.
  const st::Pose2 world_T_vehicle{5, 2, 0.3};
  const st::Pose2 world_T_object{12, 4, 1.2};
  const st::Pose2 vehicle_T_object = world_T_vehicle.Inverse() * world_T_object;
  st::TrackEstimate est;
  for (const st::Vec2& p : car) est.hull.push_back(vehicle_T_object * p);
  est.box.center = vehicle_T_object * st::Vec2(1, 0);
  est.box.yaw = vehicle_T_object.yaw;
  est.box.length = 4;
  est.box.width = 1;
  const ev::MetricMap m = ev::FinalShapeMetrics(ev::FinalShape{&est, world_T_vehicle, world_T_object}, car, {}, {});
  EXPECT_NEAR(m.at("hull_iou"), 1.0, 1e-9);
  EXPECT_NEAR(m.at("hull_coverage"), 1.0, 1e-9);
  EXPECT_NEAR(m.at("hull_excess_area"), 0.0, 1e-9);
  EXPECT_NEAR(m.at("box_iou"), 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(m.at("cell_precision")));  // no grid
}

TEST(ShapeMetrics, MapCeilingMetrics) {
  const st::Polygon car = Rect(0, 0, 4, 2);
  const ev::MetricMap none = ev::MapCeilingMetrics(nullptr, 0.0, 0, car, {}, {});
  EXPECT_EQ(none.size(), 5u);
  for (const auto& [k, v] : none) EXPECT_TRUE(std::isnan(v)) << k;
  EXPECT_DOUBLE_EQ(ev::MapCeilingMetrics(nullptr, 1.5, 2, car, {}, {}).at("map_ceiling_iou_mean"), 0.75);
  st::MapShape last;
  last.hull = Rect(0, 0, 2, 2);  // half the car
  const ev::MetricMap m = ev::MapCeilingMetrics(&last, 0.5, 1, car, {}, {});
  EXPECT_NEAR(m.at("map_ceiling_iou"), 0.5, 1e-9);
  EXPECT_EQ(m.at("map_ceiling_box_iou"), 0.0);  // no cells: the box scores 0
  EXPECT_TRUE(std::isnan(m.at("map_ceiling_cell_precision")));
  EXPECT_DOUBLE_EQ(m.at("map_ceiling_iou_mean"), 0.5);
}
