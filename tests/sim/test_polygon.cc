#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shapetrack/sim/polygon.h"
#include "shapetrack/sim/scenario.h"

namespace shapetrack::sim {
namespace {
using tracker::Polygon;
using tracker::Vec2;

// Random star-shaped (generally concave) simple polygon.
Polygon RandomStar(std::mt19937_64& rng, int n, double r_min, double r_max) {
  std::uniform_real_distribution<double> r(r_min, r_max), jitter(-0.3, 0.3);
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * (i + 0.5 + jitter(rng)) / n;
    const double rr = r(rng);
    p.emplace_back(rr * std::cos(a), rr * std::sin(a));
  }
  return p;
}

bool PointInPolygon(const Vec2& q, const Polygon& p) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    if ((p[i].y() > q.y()) != (p[j].y() > q.y()) &&
        q.x() < (p[j].x() - p[i].x()) * (q.y() - p[i].y()) / (p[j].y() - p[i].y()) + p[i].x()) {
      in = !in;
    }
  }
  return in;
}

TEST(Decomposition, RandomConcavePolygonsGiveConvexPiecesOfAtMost8VerticesPreservingArea) {
  std::mt19937_64 rng(7);
  int concave = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + static_cast<int>(rng() % 30);
    const Polygon raw = RandomStar(rng, n, 0.5, 5.0);
    if (!PolygonProblems(raw).empty()) continue;
    const Polygon poly = Normalized(raw);
    if (!IsStrictlyConvex(poly)) ++concave;
    const auto pieces = ConvexDecomposition(poly);
    double area = 0.0;
    for (const Polygon& piece : pieces) {
      ASSERT_LE(piece.size(), 8u);
      ASSERT_GE(piece.size(), 3u);
      EXPECT_TRUE(IsStrictlyConvex(piece, 1e-4)) << "trial " << trial;
      area += SignedArea(piece);
      // Each piece lies inside the polygon (its centroid does).
      EXPECT_TRUE(PointInPolygon(Centroid(piece), poly)) << "trial " << trial;
    }
    EXPECT_NEAR(area, SignedArea(poly), 1e-9 * std::max(1.0, SignedArea(poly))) << "trial " << trial;
  }
  EXPECT_GT(concave, 200);  // the test really exercises concave input
}

TEST(Decomposition, ConvexPolygonWithManyVerticesIsSplit) {
  Polygon circle;
  for (int i = 0; i < 20; ++i) circle.emplace_back(std::cos(2 * M_PI * i / 20), std::sin(2 * M_PI * i / 20));
  const auto pieces = ConvexDecomposition(circle);
  EXPECT_GE(pieces.size(), 3u);  // 20 vertices need >= 3 pieces of <= 8
  double area = 0;
  for (const auto& p : pieces) {
    EXPECT_LE(p.size(), 8u);
    area += SignedArea(p);
  }
  EXPECT_NEAR(area, SignedArea(circle), 1e-12);
}

TEST(Decomposition, EveryTemplateDecomposesAndFormsOneOutline) {
  for (const std::string& name : ShapeTemplateNames()) {
    const ShapeSpec s = ShapeTemplate(name);
    std::vector<Polygon> polys;
    for (const ShapePart& part : s.parts) {
      EXPECT_TRUE(PolygonProblems(part.polygon).empty()) << name;
      EXPECT_LT(part.z_min, part.z_max) << name;
      for (const auto& piece : ConvexDecomposition(Normalized(part.polygon))) EXPECT_LE(piece.size(), 8u) << name;
      polys.push_back(part.polygon);
    }
    const Polygon outline = UnionOutline(polys);
    EXPECT_GT(SignedArea(outline), 0.1) << name;
  }
  // The pickup is the concave one: its outline is a U, well below its hull's area.
  const ShapeSpec pickup = ShapeTemplate("pickup");
  std::vector<Polygon> polys;
  for (const auto& p : pickup.parts) polys.push_back(p.polygon);
  const Polygon outline = UnionOutline(polys);
  EXPECT_FALSE(IsStrictlyConvex(outline));
  EXPECT_LT(SignedArea(outline), 0.8 * 5.3 * 1.9);
  EXPECT_THROW(ShapeTemplate("spaceship"), std::invalid_argument);
}

TEST(PolygonProblems, ReportsEachClass) {
  EXPECT_NE(PolygonProblems({Vec2(0, 0), Vec2(1, 0)}).at(0).find("fewer than 3"), std::string::npos);
  EXPECT_NE(PolygonProblems({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}).at(0).find("zero area"), std::string::npos);
  EXPECT_NE(PolygonProblems({Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)}).at(0).find("self-intersecting"),
            std::string::npos);
  EXPECT_NE(PolygonProblems({Vec2(0, 0), Vec2(NAN, 0), Vec2(0, 1)}).at(0).find("non-finite"), std::string::npos);
  EXPECT_TRUE(PolygonProblems({Vec2(0, 0), Vec2(0, 1), Vec2(1, 0)}).empty());  // clockwise is fine
  EXPECT_GT(SignedArea(Normalized({Vec2(0, 0), Vec2(0, 1), Vec2(1, 0)})), 0.0);
  // Collinear vertices are removed.
  EXPECT_EQ(Normalized({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(2, 1)}).size(), 3u);
}

}  // namespace
}  // namespace shapetrack::sim
