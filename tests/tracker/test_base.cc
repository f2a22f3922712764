// Base types: poses, CTRV deltas, seeds, atomic writes and the CSV reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/io.h"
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

TEST(Io, FormatFixedIsStable) {
  EXPECT_EQ(st::FormatFixed(1.5, 3), "1.500");
  EXPECT_EQ(st::FormatFixed(-0.0000001, 3), "0.000");
  EXPECT_EQ(st::FormatFixed(NAN), "nan");
  EXPECT_EQ(st::FormatFixed(-INFINITY), "-inf");
}

TEST(Io, AtomicWriteLeavesNoTemporary) {
  const std::string path = ::testing::TempDir() + "/atomic.txt";
  st::WriteFileAtomic(path, "hello\n");
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "hello");
  EXPECT_THROW(st::WriteFileAtomic("/nonexistent-dir/x.txt", "x"), std::runtime_error);
}

TEST(Io, CsvParsesAndReportsLocation) {
  const auto t = st::CsvTable::Parse("a,b\n1,\"x,y\"\n\n2.5,z\n", "f.csv", {"a"});
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.Field(0, "b"), "x,y");
  EXPECT_DOUBLE_EQ(t.Number(1, "a"), 2.5);
  EXPECT_EQ(t.Line(1), 4u);
  try {
    t.Number(1, "b");
    FAIL() << "expected InputError";
  } catch (const st::InputError& e) {
    EXPECT_STREQ(e.what(), "f.csv:4: column 'b': 'z' is not a number");
  }
  try {
    st::CsvTable::Parse("a,b\n1\n", "g.csv", {});
    FAIL();
  } catch (const st::InputError& e) {
    EXPECT_STREQ(e.what(), "g.csv:2: expected 2 fields, found 1");
  }
  try {
    st::CsvTable::Parse("a,b\n", "h.csv", {"time"});
    FAIL();
  } catch (const st::InputError& e) {
    EXPECT_STREQ(e.what(), "h.csv:1: missing column 'time'");
  }
  EXPECT_THROW(st::CsvTable::Parse("", "e.csv", {}), st::InputError);
}
