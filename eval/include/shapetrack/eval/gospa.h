// GOSPA, the generalized optimal sub-pattern assignment metric (Rahmathullah, Garcia-Fernandez,
// Svensson, FUSION 2017) with alpha = 2, between estimated and true object positions.
//
//   d = ( min over assignments  sum_assigned min(d_ij, c)^p + c^p / 2 * (#missed + #false) )^(1/p)
//
// so it splits into a localization part, a missed-object part and a false-track part.
#pragma once

#include <vector>

#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::eval {

using tracker::Vec2;

struct GospaResult {
  double distance = 0.0;      ///< the GOSPA value d (m)
  double localization = 0.0;  ///< sum of d_ij^p over assigned pairs (before the 1/p power)
  double missed = 0.0;        ///< c^p / 2 * num_missed
  double false_tracks = 0.0;  ///< c^p / 2 * num_false
  int num_assigned = 0;
  int num_missed = 0;         ///< truths left unassigned
  int num_false = 0;          ///< estimates left unassigned
  std::vector<int> estimate_to_truth;  ///< truth index per estimate, -1 if false
};

/// Throws std::invalid_argument unless c > 0 and p >= 1. Pairs at distance >= c are never
/// assigned (they count as one missed + one false). Deterministic.
GospaResult Gospa(const std::vector<Vec2>& estimates, const std::vector<Vec2>& truths, double c,
                  double p);

}  // namespace shapetrack::eval
