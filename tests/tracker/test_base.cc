// Base types: poses, CTRV deltas, seeds, atomic writes and the CSV reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/common/random.h"

namespace st = shapetrack::tracker;

TEST(Geometry, WrapAngleRange) {
  EXPECT_NEAR(st::WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(st::WrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(st::WrapAngle(0.5 - 4 * M_PI), 0.5, 1e-12);
}

TEST(Geometry, PoseComposeInverse) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int i = 0; i < 100; ++i) {
    const st::Pose2 a_T_b{u(rng), u(rng), u(rng)};
    const st::Vec2 p_b(u(rng), u(rng));
    const st::Vec2 p_a = a_T_b * p_b;
    EXPECT_LT((a_T_b.Inverse() * p_a - p_b).norm(), 1e-12);
    const st::Pose2 id = a_T_b * a_T_b.Inverse();
    EXPECT_NEAR(id.x, 0, 1e-12);
    EXPECT_NEAR(id.y, 0, 1e-12);
    EXPECT_NEAR(id.yaw, 0, 1e-12);
  }
}

TEST(Geometry, CtrvDeltaClosedFormAndContinuity) {
  // Quarter circle of radius 10: v = 10, omega = 1, dt = pi/2.
  const st::Pose2 d = st::CtrvDelta(10.0, 1.0, M_PI / 2);
  EXPECT_NEAR(d.x, 10.0, 1e-9);
  EXPECT_NEAR(d.y, 10.0, 1e-9);
  EXPECT_NEAR(d.yaw, M_PI / 2, 1e-12);
  // Across the series switch the motion is continuous.
  const st::Pose2 below = st::CtrvDelta(20.0, 1e-3 * (1 - 1e-9), 0.1);
  const st::Pose2 above = st::CtrvDelta(20.0, 1e-3 * (1 + 1e-9), 0.1);
  EXPECT_NEAR(below.x, above.x, 1e-12);
  EXPECT_NEAR(below.y, above.y, 1e-12);
  const st::Pose2 straight = st::CtrvDelta(20.0, 0.0, 0.1);
  EXPECT_NEAR(straight.x, 2.0, 1e-12);
  EXPECT_NEAR(straight.y, 0.0, 1e-12);
}

TEST(Random, DerivedStreamsDiffer) {
  EXPECT_EQ(st::DeriveSeed(1, "sensor", 0), st::DeriveSeed(1, "sensor", 0));
  EXPECT_NE(st::DeriveSeed(1, "sensor", 0), st::DeriveSeed(1, "sensor", 1));
  EXPECT_NE(st::DeriveSeed(1, "sensor", 0), st::DeriveSeed(1, "tracker", 0));
  EXPECT_NE(st::DeriveSeed(1, "sensor", 0), st::DeriveSeed(2, "sensor", 0));
}
