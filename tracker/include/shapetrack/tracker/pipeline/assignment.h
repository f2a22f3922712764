// Optimal (minimum total cost) assignment of rows to columns: the Hungarian method (Kuhn-Munkres,
// shortest augmenting paths with potentials, O(n^2 m)). Used for the global nearest neighbour
// association (paper Sec. III) and for GOSPA.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace shapetrack::tracker {

struct AssignmentResult {
  std::vector<int> row_to_col;  ///< column of each row, -1 if unassigned
  std::vector<int> col_to_row;  ///< row of each column, -1 if unassigned
  double total_cost = 0.0;      ///< sum of the costs of the assigned pairs
};

/// Rectangular cost matrix (any size, also 0 x n); an entry that is +inf or NaN is forbidden.
/// Returns a matching of maximum cardinality over the allowed pairs (min(rows, cols) when the
/// allowed entries permit) and, among those, one of least total cost.
AssignmentResult SolveAssignment(const Eigen::MatrixXd& cost);

/// GNN with a gate: a pair may only be matched if cost(i, j) < `unassigned_cost`; every row or
/// column left unassigned costs `unassigned_cost / 2`. Returns the assignment that minimizes
/// the sum of matched costs plus unassigned penalties (this is the GOSPA assignment when
/// cost = min(d, c)^p and unassigned_cost = c^p).
AssignmentResult SolveGatedAssignment(const Eigen::MatrixXd& cost, double unassigned_cost);

}  // namespace shapetrack::tracker
