// The grid tracker's SIMD switch (shapetrack/tracker/grid/simd.h): the Highway definition of
// the per-hit memo location gives the scalar definition's codes bit for bit, and a tracker's
// estimates do not depend on the switch.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "grid/weigh_simd.h"
#include "shapetrack/tracker/grid/grid_tracker.h"
#include "shapetrack/tracker/grid/occupancy_grid.h"
#include "shapetrack/tracker/grid/simd.h"

namespace st = shapetrack::tracker;
namespace in = shapetrack::tracker::internal;

namespace {

/// Restores the process-wide switch after a test.
struct SimdGuard {
  bool was = st::SimdEnabled();
  ~SimdGuard() { st::SetSimdEnabled(was); }
};

std::vector<int32_t> Codes(bool simd, const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& base, const std::vector<double>& reach,
                           const in::LocateParams& p) {
  st::SetSimdEnabled(simd);
  std::vector<int32_t> code(x.size(), 12345);
  in::LocateMemoIndices(x.data(), y.data(), base.data(), reach.data(), x.size(), p, code.data());
  return code;
}

}  // namespace

TEST(WeighSimd, SimdCodesEqualTheScalarDefinition) {
  SimdGuard guard;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-3.0, 9.0), yaw(-3.2, 3.2);
  std::uniform_int_distribution<int> slot(0, 5), reach(0, 3);
  int inside = 0, outside_window = 0, outside_map = 0;
  for (int trial = 0; trial < 200; ++trial) {
    in::LocateParams p;
    p.ax = pos(rng);
    p.ay = pos(rng) * 0.3;
    const double a = yaw(rng);
    p.c = std::cos(a) / 0.1;
    p.s = std::sin(a) / 0.1;
    p.lim = trial % 7 == 0 ? 20.0 : 3000.0;  // some trials push hits outside |u|, |v| < lim
    p.x0 = -40;
    p.y0 = -24;
    p.w = 80;
    p.h = 48;
    const std::size_t n = 37 + trial % 11;  // not a multiple of any lane count: the tail runs
    std::vector<double> x(n), y(n), base(n), r(n);
    for (std::size_t k = 0; k < n; ++k) {
      x[k] = pos(rng);
      y[k] = pos(rng) * 0.5;
      base[k] = slot(rng) * p.w * p.h * 16;
      r[k] = reach(rng);
    }
    // Cell borders exactly, and values no comparison accepts.
    x[0] = p.ax + 0.3;
    y[0] = p.ay;
    x[1] = std::numeric_limits<double>::quiet_NaN();
    y[2] = std::numeric_limits<double>::infinity();
    const std::vector<int32_t> scalar = Codes(false, x, y, base, r, p);
    const std::vector<int32_t> simd = Codes(true, x, y, base, r, p);
    ASSERT_EQ(simd, scalar) << "trial " << trial << " with " << st::SimdTarget();
    for (int32_t c : scalar) {
      inside += c >= 0;
      outside_window += c == in::kOutsideWindow;
      outside_map += c == in::kOutsideMap;
      if (c >= 0) {
        EXPECT_LT(c, 6 * 80 * 48 * 16);
      }
    }
  }
  // Every kind of code occurred, so each branch was compared.
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside_window, 100);
  EXPECT_GT(outside_map, 100);
}

TEST(WeighSimd, ScalarCodeIsTheCellAndBinOfLocateHit) {
  in::LocateParams p;
  p.ax = 1.0;
  p.ay = 2.0;
  p.c = 10.0;  // yaw 0, 0.1 m cells
  p.s = 0.0;
  p.lim = 3000;
  p.x0 = -10;
  p.y0 = -10;
  p.w = 40;
  p.h = 30;
  // (1.37, 1.96) -> u = 3.7, v = -0.4: cell (3, -1), bins (2, 2).
  const int32_t c = in::LocateMemoIndex(1.37, 1.96, 0.0, 1.0, p);
  const st::CellHit h = st::LocateHit(3.7, -0.4);
  ASSERT_EQ(h.ix, 3);
  ASSERT_EQ(h.iy, -1);
  EXPECT_EQ(c, ((h.iy + 10) * 40 + (h.ix + 10)) * 16 + h.by * 4 + h.bx);
  // Reach 10 from cell x = 3 leaves the window's left edge (x0 = -10 + 10 = 0 <= 13, fine) but
  // not with reach 14.
  EXPECT_GE(in::LocateMemoIndex(1.37, 1.96, 0.0, 9.0, p), 0);
  EXPECT_EQ(in::LocateMemoIndex(1.37, 1.96, 0.0, 14.0, p), in::kOutsideWindow);
  EXPECT_EQ(in::LocateMemoIndex(400.0, 1.96, 0.0, 0.0, p), in::kOutsideMap);
}

TEST(WeighSimd, TrackerEstimatesDoNotDependOnTheSwitch) {
  SimdGuard guard;
  auto run = [](bool simd) {
    st::SetSimdEnabled(simd);
    st::GridTrackerOptions o;
    o.num_particles = 200;
    st::GridTracker t(o, 17, 0);
    std::vector<st::TrackEstimate> out;
    for (int k = 1; k <= 30; ++k) {
      const double time = 0.04 * k;
      const st::Pose2 v_T_o{12.0 + 0.2 * time, 3.0, 0.05};
      std::vector<st::ScanPoint> pts;
      for (int i = 0; i < 120; ++i) {
        const double s = 6.3 * (i + 0.5) / 120;
        const st::Vec2 p_obj = s < 1.8 ? st::Vec2(-2.25, 0.9 - s) : st::Vec2(-2.25 + (s - 1.8), -0.9);
        st::ScanPoint sp;
        sp.time = time;
        sp.p_vehicle = v_T_o * p_obj + st::Vec2(0.01 * std::sin(7.0 * i + k), 0.01 * std::cos(3.0 * i));
        sp.range = sp.p_vehicle.norm();
        sp.azimuth = std::atan2(sp.p_vehicle.y(), sp.p_vehicle.x());
        pts.push_back(sp);
      }
      t.Predict(time, st::EgoMotion{time - 0.04, time, 5.0, 0.0});
      t.Update(pts);
      if (t.IsInitialized()) out.push_back(t.Estimate());
    }
    return out;
  };
  const std::vector<st::TrackEstimate> a = run(true), b = run(false);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].reference, b[k].reference) << k;
    EXPECT_EQ(a[k].yaw, b[k].yaw) << k;
    EXPECT_EQ(a[k].speed, b[k].speed) << k;
    EXPECT_EQ(a[k].grid.probability, b[k].grid.probability) << k;
  }
}

TEST(WeighSimd, SwitchReportsItsTarget) {
  SimdGuard guard;
  st::SetSimdEnabled(false);
  EXPECT_FALSE(st::SimdEnabled());
  EXPECT_STREQ(st::SimdTarget(), "scalar");
  st::SetSimdEnabled(true);
  EXPECT_EQ(st::SimdEnabled(), st::SimdAvailable());
  if (st::SimdAvailable()) {
    EXPECT_STRNE(st::SimdTarget(), "scalar");
  }
}
