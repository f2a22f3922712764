// L-shape fitting (Zhang et al. 2017) and the box tracker's EKF on synthetic scans.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "shapetrack/tracker/baselines/box_tracker.h"
#include "synthetic.h"

namespace shapetrack::tracker {
namespace {

double AxisError(double a, double b) {  // difference modulo pi/2
  double d = std::fmod(std::abs(a - b), M_PI / 2.0);
  return std::min(d, M_PI / 2.0 - d);
}

TEST(LShape, RecoversRotatedRectangleFromTwoVisibleSides) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (double yaw : {0.0, 0.3, 0.7, 1.2, -0.4, 2.5}) {
    const OrientedBox truth{Vec2(15.0, 3.0), yaw, 4.6, 1.9};
    const Polygon c = BoxCorners(truth);
    // The two sides facing the origin.
    std::vector<Vec2> pts;
    for (int e = 0; e < 4; ++e) {
      const Vec2 a = c[e], b = c[(e + 1) % 4];
      const Vec2 normal(b.y() - a.y(), a.x() - b.x());  // outward for CCW
      if (normal.dot(-0.5 * (a + b)) <= 0.0) continue;
      for (int i = 0; i <= 30; ++i) {
        // Drawn in a fixed order (the order of function arguments is unspecified: GCC and
        // clang differ), y first as GCC did.
        const double ny = noise(rng);
        const double nx = noise(rng);
        pts.push_back(a + (b - a) * (i / 30.0) + Vec2(nx, ny));
      }
    }
    const LShapeFit fit = FitLShape(pts, BoxTrackerOptions{});
    ASSERT_TRUE(fit.valid);
    EXPECT_LT(AxisError(fit.box.yaw, yaw), 0.03) << "yaw " << yaw;
    EXPECT_LT((fit.box.center - truth.center).norm(), 0.1) << "yaw " << yaw;
    const double lmax = std::max(fit.box.length, fit.box.width);
    const double lmin = std::min(fit.box.length, fit.box.width);
    EXPECT_NEAR(lmax, 4.6, 0.1);
    EXPECT_NEAR(lmin, 1.9, 0.1);
  }
}

TEST(LShape, DegenerateInputs) {
  EXPECT_FALSE(FitLShape({}, BoxTrackerOptions{}).valid);
  const LShapeFit one = FitLShape({Vec2(1, 2)}, BoxTrackerOptions{});
  ASSERT_TRUE(one.valid);
  EXPECT_DOUBLE_EQ(one.box.length, BoxTrackerOptions{}.min_extent);
  const LShapeFit line = FitLShape({Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)}, BoxTrackerOptions{});
  EXPECT_LT(AxisError(line.box.yaw, M_PI / 4.0), 0.02);
  EXPECT_NEAR(std::max(line.box.length, line.box.width), std::sqrt(8.0), 0.02);
}

TEST(BoxTrackerOptions, ValidateNamesFields) {
  BoxTrackerOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.center_sigma = 0.0;
  o.extent_grow = 2.0;
  o.yaw_gate = 0.0;
  o.reseat_speed = std::nan("");
  o.far_edge_view = 1.5;
  o.anchor_rate_tolerance = -1.0;
  o.init_axis_tolerance = 1.0;
  const std::string e = o.Validate();
  for (const char* name : {"center_sigma", "extent_grow", "yaw_gate", "reseat_speed", "far_edge_view",
                           "anchor_rate_tolerance", "init_axis_tolerance"})
    EXPECT_NE(e.find(std::string(name) + ": "), std::string::npos) << name << " in " << e;
  BoxTrackerOptions unbounded;  // inf switches the gate and the re-seat off
  unbounded.yaw_gate = unbounded.reseat_speed = std::numeric_limits<double>::infinity();
  EXPECT_EQ(unbounded.Validate(), "");
  EXPECT_THROW(BoxTracker(o, 1), std::invalid_argument);
}

struct RunResult {
  TrackEstimate estimate;
  Vec2 truth_center;
  double truth_yaw;
};

// A car driving ahead-left of a moving ego, scanned by the two front scanners at 25 Hz.
RunResult RunCar(double speed, double yaw_rate, double duration) {
  testing::SyntheticWorld w;
  w.sensors = testing::FrontScanners();
  w.ego_speed = 8.0;
  w.ego_yaw_rate = 0.02;
  testing::SyntheticObject car;
  car.world_T_start = Pose2{25.0, 6.0, 0.4};
  car.speed = speed;
  car.yaw_rate = yaw_rate;
  w.objects = {car};
  BoxTrackerOptions opt;
  for (const SensorInfo& s : w.sensors) opt.sensor_origins.push_back(s.vehicle_T_sensor.Translation());
  BoxTracker tracker(opt, 7);
  std::mt19937_64 rng(11);
  const double period = 0.04;
  for (double t0 = 0.0; t0 < duration; t0 += period) {
    std::vector<ScanPoint> pts;
    double tsum = 0.0;
    for (int s = 0; s < 2; ++s) {
      const Scan scan = w.Sweep(s, t0, period, rng, nullptr);
      for (const ScanPoint& p : scan.points) {
        pts.push_back(p);
        tsum += p.time;
      }
    }
    const double t = pts.empty() ? t0 + period / 2 : tsum / pts.size();
    tracker.Predict(t, w.Ego(t0, t0 + period));
    tracker.Update(pts);
  }
  RunResult r;
  r.estimate = tracker.Estimate();
  const double t = r.estimate.time;
  r.truth_center = w.CenterInVehicle(0, t);
  r.truth_yaw = WrapAngle(w.objects[0].At(t).yaw - w.WorldTVehicle(t).yaw);
  return r;
}

struct Step {
  TrackEstimate estimate;
  double truth_speed;
  double truth_yaw;     ///< object heading in the vehicle frame of the estimate's time
  Vec2 truth_center;    ///< in the vehicle frame of the estimate's time
  int points;
};

// Runs one object of `w` through a box tracker (both front scanners, 25 Hz) and returns the
// estimate after every update.
std::vector<Step> RunScene(const testing::SyntheticWorld& w, double duration, bool origins,
                           BoxTrackerOptions opt = BoxTrackerOptions{}) {
  if (origins)
    for (const SensorInfo& s : w.sensors) opt.sensor_origins.push_back(s.vehicle_T_sensor.Translation());
  BoxTracker tracker(opt, 1);
  std::mt19937_64 rng(17);
  const double period = 0.04;
  std::vector<Step> steps;
  for (int i = 0; i * period < duration; ++i) {
    const double t0 = i * period;
    std::vector<ScanPoint> pts;
    double tsum = 0.0;
    for (int s = 0; s < static_cast<int>(w.sensors.size()); ++s) {
      const Scan scan = w.Sweep(s, t0, period, rng, nullptr);
      for (const ScanPoint& p : scan.points) {
        pts.push_back(p);
        tsum += p.time;
      }
    }
    const double t = pts.empty() ? t0 + period / 2 : tsum / pts.size();
    tracker.Predict(t, w.Ego(t0, t0 + period));
    tracker.Update(pts);
    Step st;
    st.estimate = tracker.Estimate();
    st.truth_speed = w.objects[0].SpeedAt(st.estimate.time);
    st.truth_yaw = WrapAngle(w.objects[0].At(st.estimate.time).yaw - w.WorldTVehicle(st.estimate.time).yaw);
    st.truth_center = w.CenterInVehicle(0, st.estimate.time);
    st.points = static_cast<int>(pts.size());
    steps.push_back(st);
  }
  return steps;
}

/// Largest heading and speed errors of the steps from `from` s on; every one must be initialized.
struct Worst {
  double yaw = 0.0, speed = 0.0;
};
Worst WorstFrom(const std::vector<Step>& steps, double from) {
  Worst w;
  for (const Step& s : steps) {
    if (s.estimate.time < from) continue;
    EXPECT_TRUE(s.estimate.initialized) << "t = " << s.estimate.time;
    w.yaw = std::max(w.yaw, std::abs(WrapAngle(s.estimate.yaw - s.truth_yaw)));
    w.speed = std::max(w.speed, std::abs(s.estimate.speed - s.truth_speed));
  }
  return w;
}

// The ego (15 m/s) overtakes a car (10 m/s) in the left lane. While it passes, the left
// scanner's FOV limit cuts the car: first its rear, then ever more of its side is outside the
// FOV, and the visible part's rear end moves forward with the ego, not with the car. The
// scanner-facing edge (the rear) is then no object edge: a center anchored at it moves at the
// ego's speed. The front end still is the car's.
TEST(BoxTracker, OvertakenCarCutByTheFovKeepsItsSpeed) {
  for (bool origins : {false, true}) {
    testing::SyntheticWorld w;
    w.sensors = testing::FrontScanners();
    w.ego_speed = 15.0;
    testing::SyntheticObject car;
    car.world_T_start = Pose2{22.0, 3.5, 0.0};
    car.speed = 10.0;
    w.objects = {car};
    const std::vector<Step> steps = RunScene(w, 6.0, origins);
    double worst = 0.0, worst_t = 0.0;
    int scored = 0;
    for (const Step& s : steps) {
      if (!s.estimate.initialized || s.points < 6) continue;
      ++scored;
      const double err = std::abs(s.estimate.speed - s.truth_speed);
      if (err > worst) worst = err, worst_t = s.estimate.time;
    }
    EXPECT_GT(scored, 50);
    EXPECT_LT(worst, 1.0) << "sensor origins " << origins << ": worst speed error at t = " << worst_t;
  }
}

// A car stopped 15 m ahead in the ego's lane (the ego stopped too, at a traffic light) shows
// only its rear face: the box's long side is the face, so the heading of a standing car is
// taken across the lane. When it drives off, its center moves along what the track thinks is
// its lateral axis, which no speed along the heading can explain (the EKF's d position / d Psi
// vanishes at v = 0): the heading has to be re-seated from the motion.
TEST(BoxTracker, CarDrivingOffFromAStopAheadGetsItsHeading) {
  for (bool origins : {false, true}) {
    testing::SyntheticWorld w;
    w.sensors = testing::FrontScanners();
    testing::SyntheticObject car;
    car.world_T_start = Pose2{18.0, 0.0, 0.0};
    car.speed = 5.0;
    car.start = 1.0;
    w.objects = {car};
    const Worst worst = WorstFrom(RunScene(w, 4.0, origins), 2.5);  // 1.5 s to see it drive off
    EXPECT_LT(worst.yaw, 0.1) << "sensor origins " << origins;
    EXPECT_LT(worst.speed, 1.0) << "sensor origins " << origins;
  }
}

// An oncoming car 70 m ahead in the next lane, seen front-on through 0.1 m range noise: the
// front face is a thin noisy strip whose fitted axis is arbitrary from scan to scan. Snapped to
// the nearest box axis, the 0.1 s course of the initialization can start the track up to
// 45 deg off, and from there the nearest of the four box axes is the wrong one.
TEST(BoxTracker, OncomingCarSeenFrontOnKeepsItsHeading) {
  for (int run = 0; run < 10; ++run) {
    testing::SyntheticWorld w;
    w.sensors = testing::FrontScanners();
    w.range_sigma = 0.1;
    w.ego_speed = 10.0;
    testing::SyntheticObject car;
    car.world_T_start = Pose2{70.0 + 3.0 * run, 3.5, M_PI};
    car.speed = 15.0;
    w.objects = {car};
    // 0.9 s to settle after the initialization
    const Worst worst = WorstFrom(RunScene(w, 2.0, true), 1.0);
    EXPECT_LT(worst.yaw, 0.15) << "run " << run;
    EXPECT_LT(worst.speed, 1.0) << "run " << run;
  }
}

// A car first seen from behind and to the right (its rear and right side, so its length is
// known), then straight from behind for 6 s: the rear face alone says nothing about the length,
// so the filtered extent must not shrink towards the face's depth, nor the center (the rear
// plus half the length) move back with it.
TEST(BoxTracker, LengthSeenOnceIsKeptWhileOnlyTheRearIsInView) {
  BoxTrackerOptions opt;
  opt.sensor_origins = {Vec2(0.0, -4.0), Vec2(0.0, 0.0)};  // beside the car's lane, behind it
  BoxTracker t(opt, 1);
  const double speed = 8.0, length = 4.5, half_width = 0.9;
  auto scan = [&](double time, bool side) {
    const double rear = 15.0 + speed * time - 0.5 * length;
    std::vector<ScanPoint> pts;
    for (int i = 0; i <= 18; ++i) {
      ScanPoint p;
      p.time = time;
      p.sensor = side ? 0 : 1;
      p.p_vehicle = Vec2(rear, -half_width + 0.1 * i);
      pts.push_back(p);
    }
    for (int i = 1; side && i <= 45; ++i) {
      ScanPoint p;
      p.time = time;
      p.sensor = 0;
      p.p_vehicle = Vec2(rear + 0.1 * i, -half_width);
      pts.push_back(p);
    }
    return pts;
  };
  double time = 0.0;
  t.Update(scan(time, true));
  for (time = 0.04; time < 1.0; time += 0.04) {
    t.Predict(time, EgoMotion{time - 0.04, time, 0.0, 0.0});
    t.Update(scan(time, true));
  }
  ASSERT_TRUE(t.IsInitialized());
  EXPECT_NEAR(t.Estimate().box.length, length, 0.1);
  for (; time < 7.0; time += 0.04) {
    t.Predict(time, EgoMotion{time - 0.04, time, 0.0, 0.0});
    t.Update(scan(time, false));
  }
  const TrackEstimate e = t.Estimate();
  EXPECT_NEAR(e.box.length, length, 0.1);
  EXPECT_NEAR(e.reference.x(), 15.0 + speed * e.time, 0.1);
  EXPECT_NEAR(e.speed, speed, 0.1);
}

TEST(BoxTracker, TracksStraightCarSpeedHeadingAndExtent) {
  const RunResult r = RunCar(12.0, 0.0, 2.5);
  ASSERT_TRUE(r.estimate.initialized);
  EXPECT_EQ(r.estimate.track, 7);
  EXPECT_NEAR(r.estimate.speed, 12.0, 0.4);
  EXPECT_LT(std::abs(WrapAngle(r.estimate.yaw - r.truth_yaw)), 0.05);
  EXPECT_LT((r.estimate.reference - r.truth_center).norm(), 0.35);
  EXPECT_NEAR(r.estimate.box.length, 4.5, 0.3);
  EXPECT_NEAR(r.estimate.box.width, 1.8, 0.3);
  ASSERT_EQ(r.estimate.hull.size(), 4u);
  // Velocity in vehicle axes is over ground: speed along yaw.
  EXPECT_NEAR(r.estimate.velocity.norm(), std::abs(r.estimate.speed), 1e-9);
}

TEST(BoxTracker, FollowsATurningCar) {
  const RunResult r = RunCar(8.0, 0.25, 3.0);
  ASSERT_TRUE(r.estimate.initialized);
  EXPECT_NEAR(r.estimate.speed, 8.0, 0.6);
  EXPECT_NEAR(r.estimate.yaw_rate, 0.25, 0.08);
  EXPECT_LT(std::abs(WrapAngle(r.estimate.yaw - r.truth_yaw)), 0.08);
  EXPECT_LT((r.estimate.reference - r.truth_center).norm(), 0.5);
}

TEST(BoxTracker, TwoStepInitializationAndMisses) {
  BoxTracker t(BoxTrackerOptions{}, 1);
  EXPECT_FALSE(t.IsInitialized());
  auto scan = [](double time, double x) {
    std::vector<ScanPoint> pts;
    for (int i = 0; i <= 20; ++i) {
      ScanPoint p;
      p.time = time;
      p.p_vehicle = Vec2(x, -1.0 + 0.1 * i);  // the rear of a car, seen from behind
      pts.push_back(p);
    }
    return pts;
  };
  t.Update(scan(0.0, 20.0));
  EXPECT_FALSE(t.IsInitialized());
  EXPECT_FALSE(t.Estimate().initialized);
  // A scan before init_baseline (0.1 s) does not complete the initialization.
  t.Predict(0.04, EgoMotion{0.0, 0.04, 0.0, 0.0});
  t.Update(scan(0.04, 20.4));
  EXPECT_FALSE(t.IsInitialized());
  t.Predict(0.1, EgoMotion{0.04, 0.1, 0.0, 0.0});
  t.Update(scan(0.1, 21.0));
  ASSERT_TRUE(t.IsInitialized());
  EXPECT_NEAR(t.Estimate().speed, 10.0, 1e-6);
  EXPECT_NEAR(t.Estimate().yaw, 0.0, 1e-6);
  // A miss: the prediction moves the box on by v * dt.
  const double x_before = t.Estimate().reference.x();
  t.Predict(0.2, EgoMotion{0.1, 0.2, 0.0, 0.0});
  t.Update({});
  EXPECT_NEAR(t.Estimate().reference.x() - x_before, 1.0, 1e-6);
  EXPECT_EQ(t.Estimate().num_points, 0);
}

TEST(BoxTracker, HeadingFlipsWhenAParkedCarDrivesOffTheOtherWay) {
  BoxTracker t(BoxTrackerOptions{}, 1);
  // The rear and left side of a car (4.5 x 1.8) whose rear edge is at x0.
  auto scan = [](double time, double x0) {
    std::vector<ScanPoint> pts;
    for (int i = 0; i <= 18; ++i) {
      ScanPoint p;
      p.time = time;
      p.p_vehicle = Vec2(x0, -0.9 + 0.1 * i);
      pts.push_back(p);
    }
    for (int i = 1; i <= 45; ++i) {
      ScanPoint p;
      p.time = time;
      p.p_vehicle = Vec2(x0 + 0.1 * i, 0.9);
      pts.push_back(p);
    }
    return pts;
  };
  // Parked, creeping back by a centimetre: initialized pointing backwards (yaw ~ pi).
  t.Update(scan(0.0, 20.0));
  t.Predict(0.12, EgoMotion{0.0, 0.12, 0.0, 0.0});
  t.Update(scan(0.12, 19.99));
  ASSERT_TRUE(t.IsInitialized());
  EXPECT_GT(std::abs(t.Estimate().yaw), 3.0);
  // Then drives off forwards at 5 m/s.
  double x = 19.99;
  for (double time = 0.16; time < 2.5; time += 0.04) {
    x += 5.0 * 0.04;
    t.Predict(time, EgoMotion{time - 0.04, time, 0.0, 0.0});
    t.Update(scan(time, x));
  }
  EXPECT_LT(std::abs(t.Estimate().yaw), 0.05);
  EXPECT_NEAR(t.Estimate().speed, 5.0, 0.3);
}

}  // namespace
}  // namespace shapetrack::tracker
