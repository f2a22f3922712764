#include "shapetrack/sim/polygon.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>

namespace shapetrack::sim {
namespace bg = boost::geometry;
using tracker::Polygon;
using tracker::Vec2;

namespace {
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint, /*ClockWise=*/false, /*Closed=*/false>;
using BMulti = bg::model::multi_polygon<BPolygon>;

BPolygon ToBoost(const Polygon& p) {
  BPolygon out;
  for (const Vec2& v : p) out.outer().emplace_back(v.x(), v.y());
  bg::correct(out);  // orientation (to CCW)
  return out;
}

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Sine of the turn at b (a -> b -> c), positive for a left turn.
double TurnSine(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 e1 = b - a, e2 = c - b;
  const double n = e1.norm() * e2.norm();
  return n > 0.0 ? Cross(e1, e2) / n : 0.0;
}

// Closed triangle test, used by ear clipping (points on the boundary count as inside).
bool InTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double eps = 1e-12;
  return Cross(b - a, p - a) >= -eps && Cross(c - b, p - b) >= -eps && Cross(a - c, p - c) >= -eps;
}

constexpr double kMinVertexDistance = 0.01;  // m; Box2D welds points closer than 0.0025 m
}  // namespace

double SignedArea(const Polygon& polygon) {
  double a = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) a += Cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * a;
}

Vec2 Centroid(const Polygon& polygon) {
  const double area = SignedArea(polygon);
  if (!(std::abs(area) > 0.0)) throw std::invalid_argument("centroid of a zero-area polygon");
  Vec2 c = Vec2::Zero();
  const std::size_t n = polygon.size();
  // Relative to the first vertex for accuracy far from the origin.
  const Vec2 o = polygon[0];
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = polygon[i] - o, q = polygon[(i + 1) % n] - o;
    c += (p + q) * Cross(p, q);
  }
  return o + c / (6.0 * area);
}

std::vector<std::string> PolygonProblems(const Polygon& polygon) {
  std::vector<std::string> problems;
  if (polygon.size() < 3) {
    problems.push_back("polygon has fewer than 3 vertices (" + std::to_string(polygon.size()) + ")");
    return problems;
  }
  for (const Vec2& v : polygon) {
    if (!std::isfinite(v.x()) || !std::isfinite(v.y())) {
      problems.push_back("polygon has a non-finite vertex");
      return problems;
    }
  }
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    if ((polygon[i] - polygon[(i + 1) % n]).norm() < kMinVertexDistance) {
      problems.push_back("polygon vertices " + std::to_string(i) + " and " +
                         std::to_string((i + 1) % n) + " are closer than 0.01 m");
      return problems;
    }
  }
  // Proper crossings of non-adjacent edges (a bow-tie has zero signed area but is no "zero
  // area" polygon: say what is wrong with it).
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      const Vec2 &a = polygon[i], &b = polygon[(i + 1) % n], &c = polygon[j], &d = polygon[(j + 1) % n];
      const double o1 = Cross(b - a, c - a), o2 = Cross(b - a, d - a);
      const double o3 = Cross(d - c, a - c), o4 = Cross(d - c, b - c);
      if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
        problems.push_back("polygon is self-intersecting (edges " + std::to_string(i) + " and " +
                           std::to_string(j) + " cross)");
        return problems;
      }
    }
  }
  if (std::abs(SignedArea(polygon)) < 1e-6) {
    problems.push_back("polygon has zero area");
    return problems;
  }
  const BPolygon b = ToBoost(polygon);
  bg::validity_failure_type failure;
  if (!bg::is_valid(b, failure)) {
    if (failure == bg::failure_self_intersections || failure == bg::failure_spikes ||
        failure == bg::failure_duplicate_points) {
      problems.push_back("polygon is self-intersecting");
    } else {
      problems.push_back(std::string("polygon is invalid: ") + bg::validity_failure_type_message(failure));
    }
  }
  return problems;
}

Polygon Normalized(const Polygon& polygon) {
  Polygon p = polygon;
  if (SignedArea(p) < 0.0) std::reverse(p.begin(), p.end());
  // Drop vertices within 0.1 mm of the chord of their neighbours (collinear for Box2D).
  bool changed = true;
  while (changed && p.size() > 3) {
    changed = false;
    for (std::size_t i = 0; i < p.size() && p.size() > 3; ++i) {
      const Vec2& a = p[(i + p.size() - 1) % p.size()];
      const Vec2& b = p[i];
      const Vec2& c = p[(i + 1) % p.size()];
      const Vec2 ac = c - a;
      const double len = ac.norm();
      const double dist = len > 0.0 ? std::abs(Cross(ac, b - a)) / len : (b - a).norm();
      const bool between = (b - a).dot(ac) > 0.0 && (b - c).dot(-ac) > 0.0;
      if (dist < 1e-4 && between) {
        p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return p;
}

bool IsStrictlyConvex(const Polygon& polygon, double eps) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (TurnSine(polygon[i], polygon[(i + 1) % n], polygon[(i + 2) % n]) <= eps) return false;
  }
  return SignedArea(polygon) > 0.0;
}

std::vector<Polygon> ConvexDecomposition(const Polygon& polygon, int max_vertices) {
  if (max_vertices < 3) throw std::invalid_argument("max_vertices must be >= 3");
  const Polygon& v = polygon;
  const std::size_t n = v.size();
  if (n < 3) throw std::invalid_argument("polygon has fewer than 3 vertices");
  constexpr double kConvexEps = 1e-4;  // sine of the smallest turn Box2D keeps reliably
  auto to_polygon = [&](const std::vector<std::size_t>& idx) {
    Polygon p;
    for (std::size_t i : idx) p.push_back(v[i]);
    return p;
  };
  if (static_cast<int>(n) <= max_vertices && IsStrictlyConvex(v, kConvexEps)) return {v};

  // Ear clipping: O(n^2) is fine for vehicle outlines.
  std::vector<std::vector<std::size_t>> pieces;
  std::vector<std::size_t> rest(n);
  for (std::size_t i = 0; i < n; ++i) rest[i] = i;
  while (rest.size() > 3) {
    const std::size_t m = rest.size();
    std::size_t best = m;
    double best_sine = -1.0;
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t ia = rest[(k + m - 1) % m], ib = rest[k], ic = rest[(k + 1) % m];
      const double s = TurnSine(v[ia], v[ib], v[ic]);
      if (s <= 1e-12) continue;
      bool ear = true;
      for (std::size_t j : rest) {
        if (j == ia || j == ib || j == ic) continue;
        if (InTriangle(v[j], v[ia], v[ib], v[ic])) { ear = false; break; }
      }
      // Prefer the fattest ear: fewer slivers for Box2D.
      if (ear && s > best_sine) { best_sine = s; best = k; }
    }
    if (best == m) throw std::invalid_argument("polygon cannot be triangulated (not simple?)");
    pieces.push_back({rest[(best + m - 1) % m], rest[best], rest[(best + 1) % m]});
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(best));
  }
  pieces.push_back(rest);

  // Hertel-Mehlhorn: merge pieces across shared diagonals while convex and small enough.
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < pieces.size() && !merged; ++a) {
      for (std::size_t b = a + 1; b < pieces.size() && !merged; ++b) {
        const auto& A = pieces[a];
        const auto& B = pieces[b];
        if (static_cast<int>(A.size() + B.size() - 2) > max_vertices) continue;
        for (std::size_t i = 0; i < A.size() && !merged; ++i) {
          const std::size_t u = A[i], w = A[(i + 1) % A.size()];
          for (std::size_t j = 0; j < B.size(); ++j) {
            if (B[j] != w || B[(j + 1) % B.size()] != u) continue;
            // A rotated to start at w and end at u; B rotated to start at u and end at w.
            std::vector<std::size_t> c;
            for (std::size_t k = 0; k < A.size(); ++k) c.push_back(A[(i + 1 + k) % A.size()]);
            for (std::size_t k = 1; k + 1 < B.size(); ++k) c.push_back(B[(j + 1 + k) % B.size()]);
            if (IsStrictlyConvex(to_polygon(c), kConvexEps)) {
              pieces[a] = c;
              pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(b));
              merged = true;
            }
            break;
          }
        }
      }
    }
  }
  std::vector<Polygon> out;
  for (const auto& idx : pieces) out.push_back(to_polygon(idx));
  return out;
}

Polygon UnionOutline(const std::vector<Polygon>& polygons) {
  if (polygons.empty()) throw std::invalid_argument("no polygons");
  if (polygons.size() == 1) return Normalized(polygons[0]);
  BMulti acc;
  acc.push_back(ToBoost(polygons[0]));
  for (std::size_t i = 1; i < polygons.size(); ++i) {
    BMulti next;
    bg::union_(acc, ToBoost(polygons[i]), next);
    acc = std::move(next);
  }
  if (acc.size() != 1) throw std::invalid_argument("shape parts do not form one connected outline");
  if (!acc[0].inners().empty()) throw std::invalid_argument("shape parts enclose a hole");
  Polygon out;
  for (const BPoint& p : acc[0].outer()) out.emplace_back(p.x(), p.y());
  // Boost may close the ring or repeat vertices; drop near-duplicates.
  Polygon clean;
  for (const Vec2& p : out) {
    if (clean.empty() || (p - clean.back()).norm() > 1e-9) clean.push_back(p);
  }
  while (clean.size() > 1 && (clean.front() - clean.back()).norm() <= 1e-9) clean.pop_back();
  return Normalized(clean);
}

double OverlapArea(const Polygon& a, const Polygon& b) {
  BPolygon pa = ToBoost(a), pb = ToBoost(b);
  bg::correct(pa);
  bg::correct(pb);
  std::vector<BPolygon> inter;
  bg::intersection(pa, pb, inter);
  double area = 0.0;
  for (const BPolygon& q : inter) area += bg::area(q);
  return area;
}

}  // namespace shapetrack::sim
