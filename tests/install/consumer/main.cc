// Uses the installed shapetrack::tracker: a car-sized box drives past a scanner at the vehicle
// origin at 5 m/s; the grid tracker, made through the factory, must find its speed and position.
// Exit 0 on success, 1 with a message otherwise (the ctest install_consumer checks the code).
#include <cmath>
#include <cstdio>
#include <vector>

#include "shapetrack/tracker/core/factory.h"

namespace st = shapetrack::tracker;

int main() {
  const double speed = 5.0, length = 4.5, width = 1.8;  // object, m/s and m
  const double x0 = 12.0, y0 = 4.0;                     // its center at t = 0 (vehicle frame)
  const double dt = 0.08;                               // 12.5 Hz scans
  st::SensorInfo sensor;  // at the vehicle origin, looking along x
  auto tracker = st::MakeObjectTracker("grid", st::TrackerOptions{}, /*seed=*/1, /*track_id=*/0, {sensor});

  double t = 0.0;
  for (int scan = 0; scan < 30; ++scan, t += dt) {
    const double cx = x0 + speed * t, cy = y0;
    // The faces the scanner sees: the rear (x = cx - length/2) and the right side (y = cy - width/2).
    std::vector<st::ScanPoint> points;
    auto add = [&](double x, double y) {
      st::ScanPoint p;
      p.time = t;
      p.p_vehicle = st::Vec2(x, y);
      p.range = std::hypot(x, y);
      p.azimuth = std::atan2(y, x);
      points.push_back(p);
    };
    for (double y = cy - width / 2; y <= cy + width / 2 + 1e-9; y += 0.15) add(cx - length / 2, y);
    for (double x = cx - length / 2 + 0.15; x <= cx + length / 2 + 1e-9; x += 0.15) add(x, cy - width / 2);
    tracker->Predict(t, st::EgoMotion{t - dt, t, 0.0, 0.0});
    tracker->Update(points);
  }

  const st::TrackEstimate e = tracker->Estimate();
  const double true_x = x0 + speed * (t - dt), true_y = y0;
  std::printf("%s: initialized %d, reference (%.2f, %.2f) m, truth (%.2f, %.2f) m, speed %.2f m/s\n",
              tracker->Name().c_str(), e.initialized ? 1 : 0, e.reference.x(), e.reference.y(),
              true_x, true_y, e.speed);
  if (!e.initialized || !std::isfinite(e.speed) || std::abs(e.speed - speed) > 1.0 ||
      std::hypot(e.reference.x() - true_x, e.reference.y() - true_y) > 1.0) {
    std::fprintf(stderr, "consumer: the tracker's estimate is off\n");
    return 1;
  }
  return 0;
}
