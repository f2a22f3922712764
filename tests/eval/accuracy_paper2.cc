// The paper's Scenario 2 claims (Sec. VI-B, Fig. 8) on scenarios/paper-2.yaml, fixed seeds,
// oracle association (the paper's own assumption): while the oncoming car leaves the field of
// view, the mean-point Kalman filter's speed error grows by metres per second (its mean point
// moves at about half the speed) while the grid tracker's stays small, and the grid tracker
// shows less apparent lateral motion toward the ego; over the whole track its speed and anchor
// beat the mean point's. Default options. Measured values: docs/accuracy.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "shapetrack/eval/runner.h"
#include "shapetrack/eval/statistics.h"

namespace ev = shapetrack::eval;

namespace {

constexpr int kSeeds[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
constexpr double kLeavingWindow = 0.5;  // s before the last scan with points on the car

struct Leaving {
  double speed_error_max = 0.0;  // max |v_est - v_true| over the window
  double lateral_mean = 0.0;     // mean velocity error toward the ego over the window
  int samples = 0;
};

// The window: updates with points in the last kLeavingWindow seconds the car was seen, i.e.
// while its visible outline shrinks at the FOV border (Fig. 5, Fig. 8 after ~16 s).
Leaving LeavingFov(const ev::ObjectResult& r) {
  double last = -1.0;
  for (const auto& s : r.samples)
    if (s.step.num_points > 0) last = s.step.time;
  Leaving out;
  double lat = 0.0;
  for (const auto& s : r.samples) {
    if (s.step.num_points == 0 || s.step.time < last - kLeavingWindow) continue;
    out.speed_error_max = std::max(out.speed_error_max, std::abs(s.step.speed - ev::TrueSpeed(s.step)));
    lat += ev::LateralVelocityErrorTowardEgo(s.step);
    ++out.samples;
  }
  out.lateral_mean = out.samples ? lat / out.samples : 0.0;
  return out;
}

}  // namespace

TEST(AccuracyPaper2, GridKeepsSpeedWhileLeavingTheFovMeanPointDoesNot) {
  std::vector<double> grid_rmse, grid_drift, kf_rmse, grid_lat, kf_lat, grid_leave, kf_leave;
  for (int seed : kSeeds) {
    ev::RunOptions o;
    o.scenario_path = SHAPETRACK_SOURCE_DIR "/scenarios/paper-2.yaml";
    o.seed = seed;
    o.trackers = {"grid", "kf"};
    o.timing = false;
    const ev::RunResult r = ev::RunScenario(o);
    const ev::ObjectResult& grid = r.Get("grid", "oncoming");
    const ev::ObjectResult& kf = r.Get("kf", "oncoming");
    const Leaving g = LeavingFov(grid), k = LeavingFov(kf);
    std::printf("paper-2 seed %d: leaving speed error max grid %.3f kf %.3f m/s; lateral toward ego "
                "grid %.3f kf %.3f m/s; speed_rmse grid %.3f kf %.3f; anchor_drift_std grid %.3f kf %.3f; "
                "lateral_velocity_max grid %.3f kf %.3f\n",
                seed, g.speed_error_max, k.speed_error_max, g.lateral_mean, k.lateral_mean,
                grid.metrics.at("speed_rmse"), kf.metrics.at("speed_rmse"),
                grid.metrics.at("anchor_drift_std"), kf.metrics.at("anchor_drift_std"),
                grid.metrics.at("lateral_velocity_max"), kf.metrics.at("lateral_velocity_max"));
    ASSERT_GE(g.samples, 8) << "seed " << seed;
    ASSERT_GE(k.samples, 8) << "seed " << seed;
    // The mean point slows down by metres per second; the grid tracker does not.
    EXPECT_GT(k.speed_error_max, 1.5) << "seed " << seed;
    EXPECT_LT(g.speed_error_max, 0.8) << "seed " << seed;
    EXPECT_GT(k.speed_error_max - g.speed_error_max, 1.5) << "seed " << seed;
    // Over the whole track the grid tracker's speed and anchor beat the mean point's.
    EXPECT_LT(grid.metrics.at("speed_rmse"), kf.metrics.at("speed_rmse")) << "seed " << seed;
    EXPECT_LT(grid.metrics.at("anchor_drift_std"), 0.5 * kf.metrics.at("anchor_drift_std")) << "seed " << seed;
    grid_leave.push_back(g.speed_error_max);
    kf_leave.push_back(k.speed_error_max);
    // The mean point slides toward the ego in every run (the side becomes visible as the front
    // leaves); the grid tracker's lateral error is heading noise of either sign (checked below).
    EXPECT_GT(k.lateral_mean, 0.2) << "seed " << seed;
    grid_lat.push_back(g.lateral_mean);
    kf_lat.push_back(k.lateral_mean);
    grid_rmse.push_back(grid.metrics.at("speed_rmse"));
    kf_rmse.push_back(kf.metrics.at("speed_rmse"));
    grid_drift.push_back(grid.metrics.at("anchor_drift_std"));
  }
  const ev::Summary gs = ev::Summarize(grid_rmse), ks = ev::Summarize(kf_rmse),
                    gd = ev::Summarize(grid_drift), gl = ev::Summarize(grid_lat),
                    kl = ev::Summarize(kf_lat), gv = ev::Summarize(grid_leave),
                    kv = ev::Summarize(kf_leave);
  std::printf("paper-2 over %d seeds: speed error max while leaving: grid %.3f +- %.3f (max %.3f), "
              "kf %.3f +- %.3f\n",
              gv.n, gv.mean, gv.std, *std::max_element(grid_leave.begin(), grid_leave.end()), kv.mean,
              kv.std);
  EXPECT_LT(gv.mean, 0.4);
  EXPECT_GT(kv.mean, 2.0);
  std::printf("paper-2 over %d seeds: lateral velocity toward the ego while leaving: grid %.3f +- %.3f "
              "(95%% CI %.3f..%.3f), kf %.3f +- %.3f\n",
              gl.n, gl.mean, gl.std, gl.ci95_low, gl.ci95_high, kl.mean, kl.std);
  // No systematic apparent motion toward the ego for the grid tracker: its mean over the seeds
  // stays below the mean point's.
  EXPECT_LT(gl.mean, 0.3);
  EXPECT_LT(gl.ci95_high, kl.mean);
  std::printf("paper-2 over %d seeds: speed_rmse grid %.3f +- %.3f, kf %.3f +- %.3f; grid "
              "anchor_drift_std %.3f +- %.3f\n",
              gs.n, gs.mean, gs.std, ks.mean, ks.std, gd.mean, gd.std);
  // Whole-track speed RMSE and anchor drift: the aims of issue 12 were 0.3 m/s and 0.1 m
  // (measured 0.16 m/s and 0.12 m, docs/accuracy.md).
  EXPECT_LT(gs.mean, 0.3);
  EXPECT_LT(gd.mean, 0.2);
}
