#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shapetrack/sim/simulation.h"

namespace shapetrack::sim {
namespace {
using tracker::Vec2;

// Independent reference: RK4 on the unicycle with a tiny step.
tracker::Pose2 Rk4(tracker::Pose2 p, double v, double a, double w, double T, int steps) {
  const double h = T / steps;
  double x = p.x, y = p.y, th = p.yaw, t = 0.0;
  auto f = [&](double tt, double thh, double* dx, double* dy) {
    *dx = (v + a * tt) * std::cos(thh);
    *dy = (v + a * tt) * std::sin(thh);
  };
  for (int i = 0; i < steps; ++i) {
    double k1x, k1y, k2x, k2y, k3x, k3y, k4x, k4y;
    f(t, th, &k1x, &k1y);
    f(t + h / 2, th + w * h / 2, &k2x, &k2y);
    f(t + h / 2, th + w * h / 2, &k3x, &k3y);
    f(t + h, th + w * h, &k4x, &k4y);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    th += w * h;
    t += h;
  }
  return tracker::Pose2{x, y, tracker::WrapAngle(th)};
}

TEST(Trajectory, SegmentsMatchAccurateNumericalIntegration) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    MotionSpec m;
    m.start = tracker::Pose2{10 * u(rng), 10 * u(rng), 3 * u(rng)};
    m.start_speed = 10 + 5 * u(rng);
    MotionSegment s;
    s.duration = 1.0 + std::abs(u(rng)) * 3;
    s.acceleration = u(rng);  // speed stays > 0 (the loader rejects negative speeds)
    // Mix of tiny (series branch) and large yaw rates.
    s.yaw_rate = (trial % 3 == 0) ? 1e-6 * u(rng) : (trial % 3 == 1 ? 0.1 * u(rng) : 1.5 * u(rng));
    m.segments.push_back(s);
    const Trajectory traj(m);
    const double T = s.duration * 0.9;
    const auto st = traj.At(T);
    const auto ref = Rk4(m.start, m.start_speed, s.acceleration, s.yaw_rate, T, 4000);
    EXPECT_NEAR(st.pose.x, ref.x, 1e-8) << trial;
    EXPECT_NEAR(st.pose.y, ref.y, 1e-8) << trial;
    EXPECT_NEAR(tracker::WrapAngle(st.pose.yaw - ref.yaw), 0.0, 1e-12);
    EXPECT_NEAR(st.speed, m.start_speed + s.acceleration * T, 1e-12);
    EXPECT_DOUBLE_EQ(st.yaw_rate, s.yaw_rate);
  }
}

TEST(Trajectory, ContinuousAcrossSegmentsAndSeriesSwitch) {
  MotionSpec m;
  m.start_speed = 10;
  m.segments.push_back(MotionSegment{1.0, std::nullopt, 1.0, 0.3});
  m.segments.push_back(MotionSegment{2.0, std::nullopt, -1.0, -0.25});
  const Trajectory traj(m);
  for (double t : {1.0, 3.0}) {
    const auto a = traj.At(t - 1e-9), b = traj.At(t + 1e-9);
    EXPECT_NEAR(a.pose.x, b.pose.x, 1e-6);
    EXPECT_NEAR(a.pose.y, b.pose.y, 1e-6);
    EXPECT_NEAR(a.speed, b.speed, 1e-6);
  }
  // Beyond the last segment: straight at the final speed.
  const auto e1 = traj.At(5.0), e2 = traj.At(6.0);
  EXPECT_NEAR(e2.pose.yaw, e1.pose.yaw, 1e-12);
  EXPECT_NEAR((Vec2(e2.pose.x, e2.pose.y) - Vec2(e1.pose.x, e1.pose.y)).norm(), 9.0, 1e-9);
  // The series branch (|w tau| < 0.5) and the closed form agree at the switch.
  MotionSpec k;
  k.start_speed = 5;
  k.segments.push_back(MotionSegment{10.0, std::nullopt, 0.5, 0.1});
  const Trajectory tk(k);
  const auto s1 = tk.At(5.0 - 1e-9), s2 = tk.At(5.0 + 1e-9);
  EXPECT_NEAR(s1.pose.x, s2.pose.x, 1e-7);
  EXPECT_NEAR(s1.pose.y, s2.pose.y, 1e-7);
}

TEST(Trajectory, WaypointsSpeedsArcsAndSharpCorners) {
  MotionSpec m;
  m.kind = MotionSpec::Kind::kWaypoints;
  m.waypoints = {Waypoint{Vec2(0, 0), 10}, Waypoint{Vec2(50, 0), 5}, Waypoint{Vec2(50, -50), 8}};
  m.corner_radius = 10;
  const Trajectory traj(m);
  // Numerical speed from positions matches the reported speed; yaw rate = v * curvature.
  double max_rate = 0;
  for (double t = 0.05; t < 10; t += 0.05) {
    const auto a = traj.At(t - 1e-5), b = traj.At(t + 1e-5), c = traj.At(t);
    const double v = std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y) / 2e-5;
    EXPECT_NEAR(v, c.speed, 1e-3) << t;
    EXPECT_NEAR(tracker::WrapAngle(b.pose.yaw - a.pose.yaw) / 2e-5, c.yaw_rate, 1e-3) << t;
    max_rate = std::max(max_rate, std::abs(c.yaw_rate));
  }
  EXPECT_GT(max_rate, 0.4);  // 5..8 m/s on a 10 m radius
  // The path passes within the arc's sagitta of the corner; the last waypoint exactly.
  double closest = 1e9;
  for (double t = 0; t < 20; t += 0.001) {
    const auto s = traj.At(t);
    closest = std::min(closest, (Vec2(s.pose.x, s.pose.y) - Vec2(50, 0)).norm());
  }
  EXPECT_NEAR(closest, 10 * (std::sqrt(2.0) - 1), 0.01);
  // Sharp corners pass exactly through the waypoint.
  m.corner_radius = 0;
  const Trajectory sharp(m);
  const double t_corner = 2 * 50 / (10 + 5.0);
  const auto at = sharp.At(t_corner);
  EXPECT_NEAR(at.pose.x, 50, 1e-9);
  EXPECT_NEAR(at.pose.y, 0, 1e-9);
  EXPECT_NEAR(at.speed, 5, 1e-9);
}

}  // namespace
}  // namespace shapetrack::sim
