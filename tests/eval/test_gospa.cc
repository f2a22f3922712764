// GOSPA (eval's scene metric) on hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "shapetrack/eval/gospa.h"

namespace shapetrack::eval {
namespace {

using tracker::Vec2;

TEST(Gospa, HandComputedCases) {
  const double c = 2.0, p = 2.0;
  // Perfect estimates: 0.
  EXPECT_NEAR(Gospa({Vec2(0, 0), Vec2(5, 5)}, {Vec2(5, 5), Vec2(0, 0)}, c, p).distance, 0.0, 1e-12);
  // One truth missed, one estimate off by 1 m: sqrt(1 + c^2/2) = sqrt(3).
  const GospaResult r = Gospa({Vec2(1, 0)}, {Vec2(0, 0), Vec2(10, 0)}, c, p);
  EXPECT_NEAR(r.distance, std::sqrt(3.0), 1e-12);
  EXPECT_EQ(r.num_assigned, 1);
  EXPECT_EQ(r.num_missed, 1);
  EXPECT_EQ(r.num_false, 0);
  EXPECT_EQ(r.estimate_to_truth, (std::vector<int>{0}));
  // Farther than c: one miss plus one false track: sqrt(c^2) = c.
  const GospaResult far = Gospa({Vec2(3, 0)}, {Vec2(0, 0)}, c, p);
  EXPECT_NEAR(far.distance, c, 1e-12);
  EXPECT_EQ(far.num_false, 1);
  EXPECT_EQ(far.num_missed, 1);
  // Empty sets.
  EXPECT_NEAR(Gospa({}, {}, c, p).distance, 0.0, 1e-12);
  EXPECT_NEAR(Gospa({}, {Vec2(0, 0), Vec2(1, 1)}, c, p).distance, std::sqrt(4.0), 1e-12);
  EXPECT_THROW(Gospa({}, {}, 0.0, 2.0), std::invalid_argument);
  EXPECT_THROW(Gospa({}, {}, 1.0, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace shapetrack::eval
