#include "shapetrack/tracker/common/hull.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shapetrack::tracker {

namespace {
double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

Polygon ConvexHull(std::vector<Vec2> points) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Vec2& p) { return !p.allFinite(); }),
               points.end());
  std::sort(points.begin(), points.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end(),
                           [](const Vec2& a, const Vec2& b) { return a == b; }),
               points.end());
  const std::size_t n = points.size();
  if (n < 3) return Polygon(points.begin(), points.end());
  Polygon hull(2 * n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // lower chain
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = n - 1, t = k + 1; i-- > 0;) {  // upper chain
    while (k >= t && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  if (hull.size() < 3) {  // all collinear: the two extreme points
    return Polygon{points.front(), points.back()};
  }
  return hull;
}

OrientedBox BoundingBoxAlong(const std::vector<Vec2>& points, double yaw) {
  OrientedBox box;
  box.yaw = WrapAngle(yaw);
  double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u;
  double lo_v = lo_u, hi_v = -lo_u;
  const double c = std::cos(yaw), s = std::sin(yaw);
  bool any = false;
  for (const Vec2& p : points) {
    if (!p.allFinite()) continue;
    any = true;
    const double u = c * p.x() + s * p.y();
    const double v = -s * p.x() + c * p.y();
    lo_u = std::min(lo_u, u);
    hi_u = std::max(hi_u, u);
    lo_v = std::min(lo_v, v);
    hi_v = std::max(hi_v, v);
  }
  if (!any) return box;
  box.length = hi_u - lo_u;
  box.width = hi_v - lo_v;
  box.center = Rotate(Vec2(0.5 * (lo_u + hi_u), 0.5 * (lo_v + hi_v)), yaw);
  return box;
}

}  // namespace shapetrack::tracker
