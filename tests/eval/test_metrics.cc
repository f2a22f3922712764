// Trajectory metrics on synthetic estimate/truth pairs with known errors.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "shapetrack/eval/metrics.h"

namespace st = shapetrack::tracker;
namespace ev = shapetrack::eval;

namespace {
// Object driving along +x at 10 m/s, ego at the origin, object at y = 5 (left of the ego).
ev::StepSample Perfect(double t) {
  ev::StepSample s;
  s.time = t;
  s.track = 1;
  s.initialized = true;
  s.world_T_object = st::Pose2{10.0 * t, 5.0, 0.0};
  s.true_cog = s.world_T_object * st::Vec2(1.5, 0.0);
  s.true_velocity = st::Vec2(10.0, 0.0);
  s.reference = s.true_cog;
  s.anchor = s.world_T_object * st::Vec2(3.0, 0.5);
  s.yaw = 0.0;
  s.speed = 10.0;
  s.velocity = s.true_velocity;
  s.ego_position = st::Vec2::Zero();
  return s;
}
}  // namespace

TEST(TrajectoryMetrics, PerfectEstimateHasZeroErrors) {
  std::vector<ev::StepSample> v;
  for (int i = 0; i < 10; ++i) v.push_back(Perfect(0.1 * i));
  const ev::MetricMap m = ev::TrajectoryMetrics(v, false);
  for (const char* k : {"position_rmse", "velocity_rmse", "speed_rmse", "heading_rmse",
                        "yaw_rate_rmse", "lateral_velocity_mean", "lateral_velocity_max",
                        "anchor_drift_std", "anchor_drift_max"})
    EXPECT_NEAR(m.at(k), 0.0, 1e-9) << k;
  EXPECT_EQ(m.at("samples"), 10);
  EXPECT_EQ(m.count("update_ms_mean"), 0u);
}

TEST(TrajectoryMetrics, KnownErrors) {
  std::vector<ev::StepSample> v;
  for (int i = 0; i < 4; ++i) {
    ev::StepSample s = Perfect(0.1 * i);
    s.reference += st::Vec2(0.3, 0.4);          // 0.5 m position error
    s.speed = 8.0;                              // 2 m/s slow
    s.velocity = st::Vec2(8.0, -1.0);           // 1 m/s toward the ego (ego is at -y)
    s.yaw = st::WrapAngle(M_PI - 0.1 + M_PI);   // wraps: heading error -0.1
    s.yaw_rate = 0.2;
    s.update_ms = i + 1;
    v.push_back(s);
  }
  v.push_back(Perfect(0.5));
  v.back().initialized = false;  // not scored
  v.back().reference += st::Vec2(100, 0);
  const ev::MetricMap m = ev::TrajectoryMetrics(v, true);
  EXPECT_NEAR(m.at("position_rmse"), 0.5, 1e-12);
  EXPECT_NEAR(m.at("speed_rmse"), 2.0, 1e-12);
  EXPECT_NEAR(m.at("velocity_rmse"), std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(m.at("heading_rmse"), 0.1, 1e-9);
  EXPECT_NEAR(m.at("yaw_rate_rmse"), 0.2, 1e-12);
  EXPECT_NEAR(m.at("lateral_velocity_mean"), 1.0, 1e-12);
  EXPECT_NEAR(m.at("lateral_velocity_max"), 1.0, 1e-12);
  EXPECT_NEAR(m.at("update_ms_mean"), (1 + 2 + 3 + 4 + 0) / 5.0, 1e-12);
  EXPECT_NEAR(m.at("update_ms_p99"), 3.96, 1e-9);  // sorted {0,1,2,3,4}, pos 3.96
}

TEST(TrajectoryMetrics, LateralSignFollowsTheEgoSide) {
  ev::StepSample s = Perfect(0.0);
  s.velocity = st::Vec2(10.0, 1.0);  // away from an ego on the right
  EXPECT_NEAR(ev::LateralVelocityErrorTowardEgo(s), -1.0, 1e-12);
  s.ego_position = st::Vec2(0.0, 20.0);  // ego now on the left of the object
  EXPECT_NEAR(ev::LateralVelocityErrorTowardEgo(s), 1.0, 1e-12);
}

TEST(TrajectoryMetrics, AnchorDriftInTrueObjectFrame) {
  // The mean-point failure mode: the "anchor" slides backward along the object by 2 m over the
  // sequence while the object drives and turns; drift is measured in the object frame.
  std::vector<ev::StepSample> v;
  for (int i = 0; i <= 4; ++i) {
    ev::StepSample s = Perfect(0.1 * i);
    s.world_T_object.yaw = 0.3 * i;
    s.anchor = s.world_T_object * st::Vec2(3.0 - 0.5 * i, 0.0);
    v.push_back(s);
  }
  const ev::MetricMap m = ev::TrajectoryMetrics(v, false);
  // Offsets from the mean: -1, -0.5, 0, 0.5, 1 -> RMS sqrt(0.5), max 1.
  EXPECT_NEAR(m.at("anchor_drift_std"), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(m.at("anchor_drift_max"), 1.0, 1e-12);
  // A fixed anchor on a turning object has no drift.
  for (auto& s : v) s.anchor = s.world_T_object * st::Vec2(3.0, 0.5);
  EXPECT_NEAR(ev::TrajectoryMetrics(v, false).at("anchor_drift_max"), 0.0, 1e-12);
}

TEST(TrajectoryMetrics, NoInitializedSampleIsNan) {
  ev::StepSample s = Perfect(0);
  s.initialized = false;
  const ev::MetricMap m = ev::TrajectoryMetrics({s}, false);
  EXPECT_TRUE(std::isnan(m.at("position_rmse")));
  EXPECT_EQ(m.at("samples"), 0);
}

TEST(SceneMetrics, MeansPerScanAndPerAssignedScan) {
  ev::SceneSums s;
  s.gospa = 6.0;
  s.localization = 3.0;
  s.false_tracks = 2.0;
  s.missed_objects = 1.0;
  s.scans = 4;
  s.assigned_scans = 2;
  const ev::MetricMap m = ev::SceneMetrics(s, std::nullopt);
  EXPECT_DOUBLE_EQ(m.at("gospa_mean"), 1.5);
  EXPECT_DOUBLE_EQ(m.at("gospa_localization_mean"), 1.5);
  EXPECT_DOUBLE_EQ(m.at("false_tracks_mean"), 0.5);
  EXPECT_DOUBLE_EQ(m.at("missed_objects_mean"), 0.25);
  EXPECT_EQ(m.count("id_switches_total"), 0u);  // oracle association
  EXPECT_DOUBLE_EQ(ev::SceneMetrics(s, 3.0).at("id_switches_total"), 3.0);
  const ev::MetricMap empty = ev::SceneMetrics(ev::SceneSums{}, std::nullopt);
  EXPECT_EQ(empty.at("gospa_mean"), 0.0);  // no scans: divided by 1, not by 0
  EXPECT_TRUE(std::isnan(empty.at("gospa_localization_mean")));
}
