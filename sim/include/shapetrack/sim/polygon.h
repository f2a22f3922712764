// Polygon helpers of the simulator: validation and convex decomposition for Box2D
// (at most 8 vertices per piece, strictly convex, no near-duplicate vertices).
#pragma once

#include <string>
#include <vector>

#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::sim {

/// Signed area (CCW positive), shoelace formula.
double SignedArea(const tracker::Polygon& polygon);
/// Area centroid; throws std::invalid_argument for zero area.
tracker::Vec2 Centroid(const tracker::Polygon& polygon);

/// Problems that make a polygon unusable ("fewer than 3 vertices", "self-intersecting",
/// "zero area", "non-finite vertex", "vertices closer than 0.01 m"); empty if fine.
/// Orientation is not checked (see Normalized).
std::vector<std::string> PolygonProblems(const tracker::Polygon& polygon);

/// CCW copy with collinear vertices removed. Precondition: PolygonProblems() is empty.
tracker::Polygon Normalized(const tracker::Polygon& polygon);

/// Splits a simple polygon (concave allowed, CCW, normalized) into strictly convex pieces of
/// at most `max_vertices` vertices (ear-clipping triangulation, then Hertel-Mehlhorn merging
/// of adjacent pieces while the result stays convex and small enough).
std::vector<tracker::Polygon> ConvexDecomposition(const tracker::Polygon& polygon,
                                                  int max_vertices = 8);

/// True if strictly convex and CCW (every turn a left turn by more than `eps`).
bool IsStrictlyConvex(const tracker::Polygon& polygon, double eps = 1e-9);

/// Union outline of several overlapping or touching simple polygons (Boost.Geometry).
/// Throws std::invalid_argument if the union is not a single polygon without holes.
tracker::Polygon UnionOutline(const std::vector<tracker::Polygon>& polygons);

/// Area of the intersection of two simple polygons (any orientation; Boost.Geometry); 0 if
/// they are disjoint or only touch.
double OverlapArea(const tracker::Polygon& a, const tracker::Polygon& b);

}  // namespace shapetrack::sim
