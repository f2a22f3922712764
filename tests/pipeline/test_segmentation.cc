// Scan merging, ground removal and polar DBSCAN on known point sets.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <functional>
#include <random>

#include "shapetrack/tracker/dbscan.h"
#include "shapetrack/tracker/scan_merge.h"
#include "shapetrack/tracker/segment.h"

namespace shapetrack::tracker {
namespace {

SensorInfo Sensor(int id, double x, double y, double yaw) {
  SensorInfo s;
  s.id = id;
  s.vehicle_T_sensor = Pose2{x, y, yaw};
  return s;
}

// A return of `sensor` at vehicle-frame point p (range/azimuth computed from the mount).
ScanPoint Point(const SensorInfo& sensor, const Vec2& p, double t = 0.0, int layer = 2) {
  ScanPoint sp;
  sp.time = t;
  sp.sensor = sensor.id;
  sp.layer = layer;
  const Vec2 p_sensor = sensor.vehicle_T_sensor.Inverse() * p;
  sp.range = p_sensor.norm();
  sp.azimuth = std::atan2(p_sensor.y(), p_sensor.x());
  sp.p_vehicle = p;
  return sp;
}

// Points along a segment a->b with spacing `step`.
std::vector<Vec2> Line(const Vec2& a, const Vec2& b, double step) {
  std::vector<Vec2> out;
  const int n = std::max(1, static_cast<int>(std::round((b - a).norm() / step)));
  for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return out;
}

TEST(Dbscan, SeparatesTwoCarsSideBySideAndOneBehindTheOther) {
  const std::vector<SensorInfo> sensors = {Sensor(0, 0, 0, 0)};
  std::vector<ScanPoint> pts;
  // Car A rear at x=20, y in [-1, 1]; car B 1.5 m to its left; car C 4 m behind A (occluded
  // parts aside, only the geometry matters here).
  for (const Vec2& p : Line(Vec2(20, -1), Vec2(20, 1), 0.1)) pts.push_back(Point(sensors[0], p));
  for (const Vec2& p : Line(Vec2(20, 2.5), Vec2(20, 4.3), 0.1)) pts.push_back(Point(sensors[0], p));
  for (const Vec2& p : Line(Vec2(24.5, -1.2), Vec2(24.5, -0.9), 0.1)) pts.push_back(Point(sensors[0], p));
  const std::vector<int> labels = PolarDbscan(pts, sensors, DbscanOptions{});
  ASSERT_EQ(labels.size(), pts.size());
  const std::size_t na = 21, nb = 19;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int expected = i < na ? 0 : (i < na + nb ? 1 : 2);
    EXPECT_EQ(labels[i], expected) << "point " << i;
  }
}

TEST(Dbscan, NeighbourhoodGrowsWithRange) {
  const std::vector<SensorInfo> sensors = {Sensor(0, 0, 0, 0)};
  DbscanOptions opt;
  // Two points 1.0 m apart across the line of sight: separate at 10 m, neighbours at 100 m
  // (beam spacing there is ~0.4 m at 0.25 deg, so a car is sampled that sparsely).
  EXPECT_FALSE(PolarNeighbours(Point(sensors[0], Vec2(10, 0)), Point(sensors[0], Vec2(10, 1.0)),
                               sensors, opt));
  EXPECT_TRUE(PolarNeighbours(Point(sensors[0], Vec2(100, 0)), Point(sensors[0], Vec2(100, 1.0)),
                              sensors, opt));
  // Along the line of sight 0.9 m is inside the radial semi-axis, 1.5 m is not.
  EXPECT_TRUE(PolarNeighbours(Point(sensors[0], Vec2(10, 0)), Point(sensors[0], Vec2(10.9, 0)),
                              sensors, opt));
  EXPECT_FALSE(PolarNeighbours(Point(sensors[0], Vec2(10, 0)), Point(sensors[0], Vec2(11.5, 0)),
                               sensors, opt));
  // Symmetric, also across scanners.
  const std::vector<SensorInfo> two = {Sensor(0, 3.6, 0.8, 0.5), Sensor(1, 3.6, -0.8, -0.5)};
  const ScanPoint a = Point(two[0], Vec2(30, 0.2)), b = Point(two[1], Vec2(30.4, 0.5));
  EXPECT_EQ(PolarNeighbours(a, b, two, opt), PolarNeighbours(b, a, two, opt));
}

TEST(Dbscan, NoiseAndMinPoints) {
  const std::vector<SensorInfo> sensors = {Sensor(0, 0, 0, 0)};
  std::vector<ScanPoint> pts = {Point(sensors[0], Vec2(10, 0)), Point(sensors[0], Vec2(10, 0.2)),
                                Point(sensors[0], Vec2(10, 0.4)), Point(sensors[0], Vec2(30, 8))};
  DbscanOptions opt;
  opt.min_points = 3;
  const std::vector<int> labels = PolarDbscan(pts, sensors, opt);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 0, -1}));
  opt.min_points = 4;  // nobody has 4 neighbours
  EXPECT_EQ(PolarDbscan(pts, sensors, opt), (std::vector<int>{-1, -1, -1, -1}));
  EXPECT_TRUE(PolarDbscan({}, sensors, opt).empty());
}

TEST(Dbscan, MatchesBruteForceClustersOnRandomSets) {
  // With min_points = 1 DBSCAN clusters are the connected components of the neighbour graph:
  // compare with a brute-force union-find over all pairs.
  const std::vector<SensorInfo> sensors = {Sensor(0, 3.6, 0.8, 0.6), Sensor(1, 3.6, -0.8, -0.6)};
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> ux(5.0, 60.0), uy(-20.0, 20.0);
  DbscanOptions opt;
  opt.min_points = 1;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<ScanPoint> pts;
    for (int i = 0; i < 150; ++i) pts.push_back(Point(sensors[i % 2], Vec2(ux(rng), uy(rng))));
    const std::vector<int> labels = PolarDbscan(pts, sensors, opt);
    std::vector<int> parent(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) parent[i] = static_cast<int>(i);
    std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (std::size_t j = i + 1; j < pts.size(); ++j)
        if (PolarNeighbours(pts[i], pts[j], sensors, opt)) parent[find(static_cast<int>(i))] = find(static_cast<int>(j));
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (std::size_t j = i + 1; j < pts.size(); ++j)
        ASSERT_EQ(labels[i] == labels[j], find(static_cast<int>(i)) == find(static_cast<int>(j)))
            << "trial " << trial << " points " << i << "," << j;
  }
}

TEST(Dbscan, ValidateNamesTheField) {
  DbscanOptions opt;
  EXPECT_EQ(opt.Validate(), "");
  opt.radial_eps = -1.0;
  opt.min_points = 0;
  const std::string e = opt.Validate();
  EXPECT_NE(e.find("radial_eps"), std::string::npos);
  EXPECT_NE(e.find("min_points"), std::string::npos);
  SegmentationOptions seg;
  seg.dbscan.tangential_eps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(seg.Validate().find("dbscan.tangential_eps"), std::string::npos);
}

TEST(Ground, DownwardLayersBeyondTheGroundRangeAreGround) {
  SensorInfo s = Sensor(0, 3.6, 0.0, 0.0);
  s.mount_height = 0.5;
  GroundOptions g;
  // Layer 0 (-1.2 deg) reaches the ground at 0.5 / tan(1.2 deg) = 23.9 m.
  const double ground_range = 0.5 / std::tan(1.2 * M_PI / 180.0);
  ScanPoint p = Point(s, Vec2(3.6 + ground_range, 0.0), 0.0, 0);
  EXPECT_NEAR(ReturnHeight(p, s), 0.0, 1e-3);
  EXPECT_TRUE(IsGroundReturn(p, s, g));
  // A car body at 15 m hit by the same layer is ~0.19 m high... at 10 m it is 0.29 m: kept.
  EXPECT_FALSE(IsGroundReturn(Point(s, Vec2(13.6, 0.0), 0.0, 0), s, g));
  // Upward layers never hit the ground.
  EXPECT_FALSE(IsGroundReturn(Point(s, Vec2(3.6 + ground_range, 0.0), 0.0, 3), s, g));
  // Pitching the scanner down brings the ground closer.
  s.pitch = -0.01;
  EXPECT_TRUE(IsGroundReturn(Point(s, Vec2(3.6 + 15.0, 0.0), 0.0, 0), s, g));
  g.enabled = false;
  EXPECT_FALSE(IsGroundReturn(p, s, g));
  // Unknown layer: never ground.
  EXPECT_FALSE(IsGroundReturn(Point(s, Vec2(30, 0), 0.0, 7), s, GroundOptions{}));
}

TEST(Segmentation, DropsGroundRingAndKeepsObjects) {
  SensorInfo s = Sensor(0, 3.6, 0.0, 0.0);
  const double ground_range = 0.5 / std::tan(1.2 * M_PI / 180.0);
  std::vector<ScanPoint> pts;
  // Ground ring of layer 0 over the whole field of view.
  for (double az = -0.9; az <= 0.9; az += 0.005)
    pts.push_back(Point(s, s.vehicle_T_sensor * (ground_range * Vec2(std::cos(az), std::sin(az))), 0.0, 0));
  const int num_ground = static_cast<int>(pts.size());
  // A car rear at 15 m on layers 1..3.
  for (int layer = 1; layer <= 3; ++layer)
    for (const Vec2& p : Line(Vec2(18.6, -0.9), Vec2(18.6, 0.9), 0.1)) pts.push_back(Point(s, p, 0.0, layer));
  const SegmentationResult r = SegmentSweep(pts, {s}, SegmentationOptions{});
  EXPECT_EQ(r.num_ground, num_ground);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(static_cast<int>(r.segments[0].indices.size()), static_cast<int>(pts.size()) - num_ground);
  EXPECT_NEAR(r.segments[0].centroid.x(), 18.6, 1e-9);
  EXPECT_NEAR(r.segments[0].centroid.y(), 0.0, 1e-9);
  // Without ground removal the ring becomes segments of its own.
  SegmentationOptions off;
  off.ground.enabled = false;
  EXPECT_GT(SegmentSweep(pts, {s}, off).segments.size(), 1u);
}

TEST(ScanMerge, SortsByTimeKeepsSourcesAndDropsInvalid) {
  const SensorInfo s0 = Sensor(0, 3.6, 0.8, 0.5), s1 = Sensor(1, 3.6, -0.8, -0.5);
  Scan a, b;
  a.sensor = 0;
  a.start_time = 0.0;
  a.end_time = 0.04;
  b.sensor = 1;
  b.start_time = 0.01;
  b.end_time = 0.05;
  a.points = {Point(s0, Vec2(10, 1), 0.00), Point(s0, Vec2(10, 2), 0.02), Point(s0, Vec2(10, 3), 0.04)};
  b.points = {Point(s1, Vec2(10, -1), 0.01), Point(s1, Vec2(10, -2), 0.02), Point(s1, Vec2(10, -3), 0.03)};
  b.points[2].range = std::numeric_limits<double>::quiet_NaN();
  a.points[1].range = 400.0;  // beyond max_range
  const MergedScan m = MergeScans({a, b}, {s0, s1});
  EXPECT_EQ(m.scan.sensor, -1);
  EXPECT_EQ(m.dropped_invalid_points, 2);
  EXPECT_DOUBLE_EQ(m.scan.start_time, 0.0);
  EXPECT_DOUBLE_EQ(m.scan.end_time, 0.05);
  ASSERT_EQ(m.scan.points.size(), 4u);
  const std::vector<std::pair<int, int>> expected = {{0, 0}, {1, 0}, {1, 1}, {0, 2}};
  EXPECT_EQ(m.source, expected);
  for (std::size_t i = 1; i < m.scan.points.size(); ++i)
    EXPECT_LE(m.scan.points[i - 1].time, m.scan.points[i].time);
}

}  // namespace
}  // namespace shapetrack::tracker
