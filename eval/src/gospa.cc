#include "shapetrack/eval/gospa.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "shapetrack/tracker/pipeline/assignment.h"

namespace shapetrack::eval {

using tracker::AssignmentResult;
using tracker::SolveGatedAssignment;

GospaResult Gospa(const std::vector<Vec2>& estimates, const std::vector<Vec2>& truths, double c,
                  double p) {
  if (!(c > 0.0) || !std::isfinite(c)) throw std::invalid_argument("GOSPA: c must be > 0");
  if (!(p >= 1.0) || !std::isfinite(p)) throw std::invalid_argument("GOSPA: p must be >= 1");
  const int n = static_cast<int>(estimates.size());
  const int m = static_cast<int>(truths.size());
  const double cp = std::pow(c, p);
  Eigen::MatrixXd cost(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) cost(i, j) = std::pow(std::min((estimates[i] - truths[j]).norm(), c), p);
  // alpha = 2: an unassigned estimate or truth costs c^p / 2; a pair only helps if d < c.
  const AssignmentResult a = SolveGatedAssignment(cost, cp);
  GospaResult r;
  r.estimate_to_truth = a.row_to_col;
  for (int i = 0; i < n; ++i) {
    if (a.row_to_col[i] < 0) continue;
    ++r.num_assigned;
    r.localization += cost(i, a.row_to_col[i]);
  }
  r.num_false = n - r.num_assigned;
  r.num_missed = m - r.num_assigned;
  r.missed = 0.5 * cp * r.num_missed;
  r.false_tracks = 0.5 * cp * r.num_false;
  r.distance = std::pow(r.localization + r.missed + r.false_tracks, 1.0 / p);
  return r;
}

}  // namespace shapetrack::eval
