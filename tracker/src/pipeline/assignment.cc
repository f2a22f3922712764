#include "shapetrack/tracker/pipeline/assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shapetrack::tracker {
namespace {

bool Allowed(double c) { return std::isfinite(c); }

// Hungarian method with row/column potentials and shortest augmenting paths for an n x m matrix
// with n <= m and all entries finite: assigns every row to a distinct column at least total cost.
std::vector<int> SolveDense(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  const int m = static_cast<int>(a.cols());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);  // p[j]: row (1-based) matched to column j
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

}  // namespace

AssignmentResult SolveAssignment(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  AssignmentResult result;
  result.row_to_col.assign(rows, -1);
  result.col_to_row.assign(cols, -1);
  if (rows == 0 || cols == 0) return result;

  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j)
      if (Allowed(cost(i, j))) {
        lo = std::min(lo, cost(i, j));
        hi = std::max(hi, cost(i, j));
      }
  if (!std::isfinite(lo)) return result;  // nothing allowed
  // Forbidden pairs cost more than any spread of allowed sums, so the dense optimum first
  // minimizes the number of forbidden pairs (maximum cardinality) and then the allowed cost.
  const int k = std::min(rows, cols);
  const double big = (hi - lo) * k + 1.0;
  const bool transpose = rows > cols;
  Eigen::MatrixXd a(transpose ? cols : rows, transpose ? rows : cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const double c = Allowed(cost(i, j)) ? cost(i, j) - lo : big;
      if (transpose)
        a(j, i) = c;
      else
        a(i, j) = c;
    }
  const std::vector<int> match = SolveDense(a);
  for (int r = 0; r < static_cast<int>(match.size()); ++r) {
    const int i = transpose ? match[r] : r;
    const int j = transpose ? r : match[r];
    if (i < 0 || j < 0 || !Allowed(cost(i, j))) continue;
    result.row_to_col[i] = j;
    result.col_to_row[j] = i;
    result.total_cost += cost(i, j);
  }
  return result;
}

AssignmentResult SolveGatedAssignment(const Eigen::MatrixXd& cost, double unassigned_cost) {
  const int n = static_cast<int>(cost.rows());
  const int m = static_cast<int>(cost.cols());
  AssignmentResult result;
  result.row_to_col.assign(n, -1);
  result.col_to_row.assign(m, -1);
  if (n == 0 || m == 0) return result;
  const double inf = std::numeric_limits<double>::infinity();
  // Square (n + m) problem: row i may take column j (gated pair) or its own "unassigned"
  // column n+... ; column j may be left to its own "unassigned" row; dummies pair at 0 cost.
  const double half = 0.5 * unassigned_cost;
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(n + m, m + n, inf);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j)
      if (Allowed(cost(i, j)) && cost(i, j) < unassigned_cost) a(i, j) = cost(i, j);
    a(i, m + i) = half;
  }
  for (int j = 0; j < m; ++j) a(n + j, j) = half;
  a.bottomRightCorner(m, n).setZero();
  const AssignmentResult full = SolveAssignment(a);
  for (int i = 0; i < n; ++i) {
    const int j = full.row_to_col[i];
    if (j >= 0 && j < m) {
      result.row_to_col[i] = j;
      result.col_to_row[j] = i;
      result.total_cost += cost(i, j);
    }
  }
  return result;
}

}  // namespace shapetrack::tracker
