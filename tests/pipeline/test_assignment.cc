// Hungarian assignment and GOSPA against brute force on small random matrices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "shapetrack/tracker/pipeline/assignment.h"

namespace shapetrack::tracker {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Enumerates every partial matching; `score` turns (pairs, cost sum) into the objective.
void Enumerate(const Eigen::MatrixXd& c, int row, std::vector<char>& used_col, int pairs,
               double sum, const std::function<void(int, double)>& visit) {
  if (row == c.rows()) {
    visit(pairs, sum);
    return;
  }
  Enumerate(c, row + 1, used_col, pairs, sum, visit);  // row unassigned
  for (int j = 0; j < c.cols(); ++j) {
    if (used_col[j] || !std::isfinite(c(row, j))) continue;
    used_col[j] = 1;
    Enumerate(c, row + 1, used_col, pairs + 1, sum + c(row, j), visit);
    used_col[j] = 0;
  }
}

// Brute force of SolveAssignment's contract: maximum cardinality, then minimum cost.
std::pair<int, double> BruteMaxCardMinCost(const Eigen::MatrixXd& c) {
  int best_pairs = -1;
  double best = kInf;
  std::vector<char> used(c.cols(), 0);
  Enumerate(c, 0, used, 0, 0.0, [&](int pairs, double sum) {
    if (pairs > best_pairs || (pairs == best_pairs && sum < best)) {
      best_pairs = pairs;
      best = sum;
    }
  });
  return {best_pairs, best};
}

double BruteGated(const Eigen::MatrixXd& c, double u) {
  Eigen::MatrixXd g = c;
  for (int i = 0; i < g.rows(); ++i)
    for (int j = 0; j < g.cols(); ++j)
      if (!(g(i, j) < u)) g(i, j) = kInf;
  double best = kInf;
  std::vector<char> used(g.cols(), 0);
  const double n_total = static_cast<double>(g.rows() + g.cols());
  Enumerate(g, 0, used, 0, 0.0, [&](int pairs, double sum) {
    best = std::min(best, sum + 0.5 * u * (n_total - 2.0 * pairs));
  });
  return best;
}

void CheckConsistent(const AssignmentResult& r, const Eigen::MatrixXd& c) {
  ASSERT_EQ(r.row_to_col.size(), static_cast<std::size_t>(c.rows()));
  ASSERT_EQ(r.col_to_row.size(), static_cast<std::size_t>(c.cols()));
  double sum = 0.0;
  for (int i = 0; i < c.rows(); ++i) {
    const int j = r.row_to_col[i];
    if (j < 0) continue;
    ASSERT_LT(j, c.cols());
    EXPECT_EQ(r.col_to_row[j], i);
    EXPECT_TRUE(std::isfinite(c(i, j))) << "forbidden pair used";
    sum += c(i, j);
  }
  EXPECT_NEAR(sum, r.total_cost, 1e-9);
}

TEST(Assignment, KnownThreeByThree) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  const AssignmentResult r = SolveAssignment(c);
  EXPECT_DOUBLE_EQ(r.total_cost, 5.0);  // (0,1) + (1,0) + (2,2)
  EXPECT_EQ(r.row_to_col, (std::vector<int>{1, 0, 2}));
}

TEST(Assignment, EmptyAndAllForbidden) {
  EXPECT_TRUE(SolveAssignment(Eigen::MatrixXd(0, 4)).row_to_col.empty());
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(3, 0)).row_to_col, (std::vector<int>{-1, -1, -1}));
  const AssignmentResult r = SolveAssignment(Eigen::MatrixXd::Constant(2, 2, kInf));
  EXPECT_EQ(r.row_to_col, (std::vector<int>{-1, -1}));
}

TEST(Assignment, PrefersMoreAllowedPairsOverCheaperFewer) {
  // Row 0 alone on column 0 is cheapest, but then row 1 (which can only take column 0) is
  // left out; the contract is maximum cardinality first.
  Eigen::MatrixXd c(2, 2);
  c << 0.0, 10.0,  //
      1.0, kInf;
  const AssignmentResult r = SolveAssignment(c);
  EXPECT_EQ(r.row_to_col, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(r.total_cost, 11.0);
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<int> size(1, 6);
  std::uniform_real_distribution<double> value(-5.0, 20.0);
  std::bernoulli_distribution forbid(0.25);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = size(rng), m = size(rng);
    Eigen::MatrixXd c(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) c(i, j) = forbid(rng) ? kInf : value(rng);
    const AssignmentResult r = SolveAssignment(c);
    CheckConsistent(r, c);
    const auto [pairs, cost] = BruteMaxCardMinCost(c);
    const int got_pairs = static_cast<int>(
        std::count_if(r.row_to_col.begin(), r.row_to_col.end(), [](int j) { return j >= 0; }));
    ASSERT_EQ(got_pairs, pairs) << "trial " << trial;
    ASSERT_NEAR(r.total_cost, cost, 1e-9) << "trial " << trial;
  }
}

TEST(Assignment, GatedMatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(777);
  std::uniform_int_distribution<int> size(0, 6);
  std::uniform_real_distribution<double> value(0.0, 10.0);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = size(rng), m = size(rng);
    Eigen::MatrixXd c(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) c(i, j) = value(rng);
    const double u = 6.0;
    const AssignmentResult r = SolveGatedAssignment(c, u);
    int pairs = 0;
    for (int i = 0; i < n; ++i) {
      if (r.row_to_col[i] < 0) continue;
      ++pairs;
      EXPECT_LT(c(i, r.row_to_col[i]), u) << "pair outside the gate";
    }
    const double objective = r.total_cost + 0.5 * u * (n + m - 2 * pairs);
    ASSERT_NEAR(objective, BruteGated(c, u), 1e-9) << "trial " << trial;
  }
}

}  // namespace
}  // namespace shapetrack::tracker
