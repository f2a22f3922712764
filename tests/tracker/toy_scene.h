// A minimal scene for the tracker tests and benchmarks, without the simulator: one rigid
// polygon moving on a CTRV curve, seen by one ideal scanner at the vehicle origin that sweeps
// its rays over time while the ego vehicle drives its own CTRV curve. Only the part of the
// outline that faces the scanner is hit (first intersection of each ray).
#pragma once

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::toy {

using tracker::Polygon;
using tracker::Pose2;
using tracker::Vec2;

struct Scene {
  Polygon outline;                  ///< object frame, origin = center of gravity (bbox center)
  Pose2 world_T_object0;            ///< at t = 0
  double object_speed = 7.0;        ///< m/s
  double object_yaw_rate = 0.15;    ///< rad/s
  double ego_speed = 2.0;
  double ego_yaw_rate = 0.05;
  double range_sigma = 0.03;        ///< m
  double fov = 80.0 * M_PI / 180;   ///< half field of view, rad
  double resolution = 0.25 * M_PI / 180;
  double sweep_time = 0.04;         ///< s, rays spread evenly over [t0, t0 + sweep_time]

  Pose2 WorldTObject(double t) const {
    return world_T_object0 * tracker::CtrvDelta(object_speed, object_yaw_rate, t);
  }
  Pose2 WorldTVehicle(double t) const { return tracker::CtrvDelta(ego_speed, ego_yaw_rate, t); }
  tracker::EgoMotion Ego(double t0, double t1) const {
    return tracker::EgoMotion{t0, t1, ego_speed, ego_yaw_rate};
  }
  /// The scanner as a tracker is told about it: at the vehicle origin, this field of view.
  tracker::SensorInfo Sensor() const {
    tracker::SensorInfo s;
    s.id = 0;
    s.min_azimuth = -fov;
    s.max_azimuth = fov;
    s.range_sigma = range_sigma;
    return s;
  }

  /// One sweep starting at t0. Rays outside the object's angular span are skipped.
  std::vector<tracker::ScanPoint> Sweep(double t0, std::mt19937_64& rng) const {
    std::normal_distribution<double> noise(0.0, range_sigma);
    std::vector<tracker::ScanPoint> out;
    const int rays = static_cast<int>(std::floor(2 * fov / resolution)) + 1;
    // Angular span of the object at t0 (plus a margin for the motion during the sweep).
    const Pose2 v_T_o0 = WorldTVehicle(t0).Inverse() * WorldTObject(t0);
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec2& p : outline) {
      const Vec2 q = v_T_o0 * p;
      const double a = std::atan2(q.y(), q.x());
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    if (hi - lo > M_PI) return out;  // wraps behind the sensor: not in view
    lo -= 0.05;
    hi += 0.05;
    std::vector<Vec2> poly(outline.size());
    for (int k = 0; k < rays; ++k) {
      const double bearing = -fov + k * resolution;
      if (bearing < lo || bearing > hi) continue;
      const double t = t0 + sweep_time * k / std::max(1, rays - 1);
      const Pose2 v_T_o = WorldTVehicle(t).Inverse() * WorldTObject(t);
      for (std::size_t i = 0; i < outline.size(); ++i) poly[i] = v_T_o * outline[i];
      const Vec2 d(std::cos(bearing), std::sin(bearing));
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2& a = poly[i];
        const Vec2& b = poly[(i + 1) % poly.size()];
        const Vec2 e = b - a;
        const double den = d.x() * (-e.y()) - d.y() * (-e.x());
        if (std::abs(den) < 1e-12) continue;
        // origin + r d = a + s e
        const double r = (a.x() * (-e.y()) - a.y() * (-e.x())) / den;
        const double s = (d.x() * a.y() - d.y() * a.x()) / den;
        if (r > 0.1 && s >= 0.0 && s <= 1.0) best = std::min(best, r);
      }
      if (!std::isfinite(best)) continue;
      tracker::ScanPoint sp;
      sp.time = t;
      sp.azimuth = bearing;
      sp.range = best + noise(rng);
      sp.p_vehicle = sp.range * d;
      out.push_back(sp);
    }
    return out;
  }
};

/// A pickup-like concave outline, 5 m x 2 m, open notch at the rear, bbox center at the origin.
inline Polygon ConcaveCar() {
  return {{2.5, -1.0}, {2.5, 1.0}, {-2.5, 1.0}, {-2.5, 0.6},
          {-1.0, 0.6}, {-1.0, -0.6}, {-2.5, -0.6}, {-2.5, -1.0}};
}

}  // namespace shapetrack::toy
