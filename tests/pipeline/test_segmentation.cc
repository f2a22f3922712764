// Scan merging, ground removal and polar DBSCAN on known point sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <random>
#include <stdexcept>

#include "shapetrack/tracker/pipeline/dbscan.h"
#include "shapetrack/tracker/pipeline/scan_merge.h"
#include "shapetrack/tracker/pipeline/segment.h"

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

// DBSCAN by its definition, O(n^2): core points have >= min_points neighbours (themselves
// included), clusters are the connected components of the core points numbered in order of their
// lowest core index, a border point takes the lowest cluster number among its core neighbours.
std::vector<int> BruteForceDbscan(const std::vector<ScanPoint>& pts, const std::vector<SensorInfo>& sensors,
                                  const DbscanOptions& opt) {
  const int n = static_cast<int>(pts.size());
  std::vector<std::vector<char>> nb(n, std::vector<char>(n, 0));
  std::vector<char> core(n, 0);
  for (int i = 0; i < n; ++i) {
    int count = 0;
    for (int j = 0; j < n; ++j) {
      nb[i][j] = i == j || PolarNeighbours(pts[i], pts[j], sensors, opt);
      count += nb[i][j];
    }
    core[i] = count >= opt.min_points;
  }
  std::vector<int> labels(n, -1);
  int cluster = 0;
  for (int i = 0; i < n; ++i) {
    if (!core[i] || labels[i] >= 0) continue;
    std::vector<int> stack = {i};
    labels[i] = cluster;
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      for (int b = 0; b < n; ++b)
        if (core[b] && labels[b] < 0 && nb[a][b]) {
          labels[b] = cluster;
          stack.push_back(b);
        }
    }
    ++cluster;
  }
  for (int i = 0; i < n; ++i) {
    if (core[i]) continue;
    for (int j = 0; j < n; ++j)
      if (core[j] && nb[i][j] && (labels[i] < 0 || labels[j] < labels[i])) labels[i] = labels[j];
  }
  return labels;
}

TEST(Dbscan, EqualsTheBruteForceDefinitionOnRandomSetsWithDenseClumps) {
  // Sparse scatter plus dense clumps (many points per grid cell, the fast path) and lines, for
  // several min_points: labels must equal the definition exactly, numbering and border rule included.
  const std::vector<SensorInfo> sensors = {Sensor(0, 3.6, 0.8, 0.6), Sensor(1, 3.6, -0.8, -0.6)};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(2.0, 80.0), uy(-25.0, 25.0), unit(0.0, 1.0);
  std::normal_distribution<double> clump(0.0, 0.4);
  int clusters_seen = 0, borders_seen = 0, noise_seen = 0;
  for (int trial = 0; trial < 40; ++trial) {
    DbscanOptions opt;
    opt.min_points = 1 + trial % 5;
    if (trial % 4 == 3) {  // other neighbourhood shapes
      opt.radial_eps = 0.3 + 1.5 * unit(rng);
      opt.tangential_eps = 0.2 + 0.8 * unit(rng);
      opt.radial_eps_per_m = 0.02 * unit(rng);
      opt.tangential_eps_rad = 0.03 * unit(rng);
    }
    std::vector<ScanPoint> pts;
    const int scatter = 60 + static_cast<int>(unit(rng) * 120);
    for (int i = 0; i < scatter; ++i) pts.push_back(Point(sensors[i % 2], Vec2(ux(rng), uy(rng))));
    for (int c = 0; c < 4; ++c) {
      const Vec2 center(ux(rng), uy(rng));
      for (int i = 0; i < 40; ++i) pts.push_back(Point(sensors[(c + i) % 2], center + Vec2(clump(rng), clump(rng))));
    }
    const Vec2 a(ux(rng), uy(rng)), b(ux(rng), uy(rng));
    for (const Vec2& p : Line(a, b, 0.3 + unit(rng))) pts.push_back(Point(sensors[0], p));
    std::shuffle(pts.begin(), pts.end(), rng);
    const std::vector<int> expected = BruteForceDbscan(pts, sensors, opt);
    ASSERT_EQ(PolarDbscan(pts, sensors, opt), expected) << "trial " << trial << " min_points " << opt.min_points;
    std::vector<int> count(pts.size(), 0);
    for (int l : expected) {
      if (l < 0) ++noise_seen; else ++count[static_cast<std::size_t>(l)];
      clusters_seen = std::max(clusters_seen, l + 1);
    }
    // A border point: not core under the definition but labelled.
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (expected[i] < 0) continue;
      int nbs = 0;
      for (std::size_t j = 0; j < pts.size(); ++j) nbs += i == j || PolarNeighbours(pts[i], pts[j], sensors, opt);
      borders_seen += nbs < opt.min_points;
    }
  }
  // The sets exercise every case of the definition.
  EXPECT_GT(clusters_seen, 5);
  EXPECT_GT(borders_seen, 10);
  EXPECT_GT(noise_seen, 10);
}

TEST(Dbscan, DenseObjectIsOneClusterAndNonFinitePointsAreNoise) {
  const std::vector<SensorInfo> sensors = {Sensor(0, 0, 0, 0)};
  std::vector<ScanPoint> pts;
  for (int i = 0; i < 20000; ++i) pts.push_back(Point(sensors[0], Vec2(12.0 + 4.5 * (i % 1000) / 1000.0, 2.0 + 0.001 * (i / 1000))));
  ScanPoint bad = Point(sensors[0], Vec2(12, 2));
  bad.p_vehicle = Vec2(std::numeric_limits<double>::quiet_NaN(), 2.0);
  pts.push_back(bad);
  bad.p_vehicle = Vec2(std::numeric_limits<double>::infinity(), 2.0);
  pts.push_back(bad);
  const std::vector<int> labels = PolarDbscan(pts, sensors, DbscanOptions{});
  for (std::size_t i = 0; i + 2 < pts.size(); ++i) ASSERT_EQ(labels[i], 0) << i;
  EXPECT_EQ(labels[pts.size() - 2], -1);
  EXPECT_EQ(labels[pts.size() - 1], -1);
  DbscanOptions one;
  one.min_points = 1;  // then every point is core: an isolated one is its own cluster
  const std::vector<int> l1 = PolarDbscan(pts, sensors, one);
  EXPECT_EQ(l1[pts.size() - 2], 1);
  EXPECT_EQ(l1[pts.size() - 1], 2);
  DbscanOptions invalid;
  invalid.tangential_eps = 0.0;
  EXPECT_THROW(PolarDbscan(pts, sensors, invalid), std::invalid_argument);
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
