// Test-only synthetic laser scans: boxes and wall segments ray-cast from the scanners, with
// range noise and per-point timestamps across the sweep. Labels are returned beside the scan
// (never inside it), exactly as the simulator keeps truth apart.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::tracker::testing {

struct SyntheticObject {
  double length = 4.5;
  double width = 1.8;
  Pose2 world_T_start;   ///< center pose at t = 0
  double speed = 0.0;    ///< m/s over ground along yaw
  double yaw_rate = 0.0; ///< rad/s
  double start = 0.0;    ///< s; stands at world_T_start until then, then moves
  double appear = -1e9, disappear = 1e9;

  Pose2 At(double t) const { return world_T_start * CtrvDelta(speed, yaw_rate, std::max(0.0, t - start)); }
  double SpeedAt(double t) const { return t >= start ? speed : 0.0; }
  bool Present(double t) const { return t >= appear && t < disappear; }
};

struct SyntheticWorld {
  std::vector<SyntheticObject> objects;
  std::vector<std::pair<Vec2, Vec2>> walls;  ///< static segments, world frame
  Pose2 world_T_vehicle_start;
  double ego_speed = 0.0;
  double ego_yaw_rate = 0.0;
  std::vector<SensorInfo> sensors;
  double azimuth_step = 0.25 * M_PI / 180.0;
  double range_sigma = 0.03;
  std::vector<int> layers = {1, 2};  ///< layers cast (elevation ignored for objects)
  /// Also cast layer 0 downwards: it returns the flat ground (label kGround) where it reaches
  /// it (SensorInfo mount_height / pitch / layer_elevation) before any object.
  bool ground = false;
  static constexpr int kGround = -999;

  Pose2 WorldTVehicle(double t) const { return world_T_vehicle_start * CtrvDelta(ego_speed, ego_yaw_rate, t); }

  EgoMotion Ego(double t0, double t1) const { return EgoMotion{t0, t1, ego_speed, ego_yaw_rate}; }

  static std::optional<double> RayHit(const Vec2& o, const Vec2& dir, const Vec2& a, const Vec2& b) {
    const Vec2 e = b - a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < 1e-12) return std::nullopt;
    const Vec2 w = a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * dir.y() - w.y() * dir.x()) / den;
    if (t <= 1e-6 || u < 0.0 || u > 1.0) return std::nullopt;
    return t;
  }

  /// One sweep of `sensor_index` over [t0, t0 + period]; labels[i] = object index, or -1 - wall.
  Scan Sweep(int sensor_index, double t0, double period, std::mt19937_64& rng,
             std::vector<int>* labels) const {
    const SensorInfo& s = sensors[static_cast<std::size_t>(sensor_index)];
    Scan scan;
    scan.sensor = s.id;
    scan.start_time = t0;
    scan.end_time = t0 + period;
    std::normal_distribution<double> noise(0.0, range_sigma);
    const int n = static_cast<int>(std::floor((s.max_azimuth - s.min_azimuth) / azimuth_step)) + 1;
    for (int k = 0; k < n; ++k) {
      const double az = s.min_azimuth + k * azimuth_step;
      const double t = t0 + period * k / std::max(1, n - 1);
      const Pose2 world_T_sensor = WorldTVehicle(t) * s.vehicle_T_sensor;
      const Vec2 o = world_T_sensor.Translation();
      const Vec2 dir = Rotate(Vec2(std::cos(az), std::sin(az)), world_T_sensor.yaw);
      double best = s.max_range;
      int label = -1000;
      for (std::size_t i = 0; i < objects.size(); ++i) {
        if (!objects[i].Present(t)) continue;
        const Pose2 p = objects[i].At(t);
        const double hl = 0.5 * objects[i].length, hw = 0.5 * objects[i].width;
        const Vec2 c[4] = {p * Vec2(-hl, -hw), p * Vec2(hl, -hw), p * Vec2(hl, hw), p * Vec2(-hl, hw)};
        for (int e = 0; e < 4; ++e)
          if (auto h = RayHit(o, dir, c[e], c[(e + 1) % 4]); h && *h < best) {
            best = *h;
            label = static_cast<int>(i);
          }
      }
      for (std::size_t w = 0; w < walls.size(); ++w)
        if (auto h = RayHit(o, dir, walls[w].first, walls[w].second); h && *h < best) {
          best = *h;
          label = -1 - static_cast<int>(w);
        }
      if (ground) {
        const double angle = s.pitch + s.layer_elevation[0];
        const double d = angle < 0.0 ? s.mount_height / std::tan(-angle) : 1e300;
        if (d < best || label != -1000) {
          ScanPoint p;
          p.time = t;
          p.sensor = s.id;
          p.layer = 0;
          p.azimuth = az;
          p.range = std::min(d, best) + noise(rng);
          p.p_vehicle = s.vehicle_T_sensor * (p.range * Vec2(std::cos(az), std::sin(az)));
          scan.points.push_back(p);
          if (labels) labels->push_back(d < best ? kGround : label);
        }
      }
      if (label == -1000) continue;
      for (int layer : layers) {
        ScanPoint p;
        p.time = t;
        p.sensor = s.id;
        p.layer = layer;
        p.azimuth = az;
        p.range = best + noise(rng);
        p.p_vehicle = s.vehicle_T_sensor * (p.range * Vec2(std::cos(az), std::sin(az)));
        scan.points.push_back(p);
        if (labels) labels->push_back(label);
      }
    }
    return scan;
  }

  /// Object center in the vehicle frame of time t.
  Vec2 CenterInVehicle(int object, double t) const {
    return WorldTVehicle(t).Inverse() * objects[static_cast<std::size_t>(object)].At(t).Translation();
  }
};

/// Two LD-MRS-like scanners at the front corners, 85 deg FOV each, looking slightly outward.
inline std::vector<SensorInfo> FrontScanners() {
  SensorInfo left, right;
  left.id = 0;
  left.vehicle_T_sensor = Pose2{3.6, 0.8, 0.35};
  right.id = 1;
  right.vehicle_T_sensor = Pose2{3.6, -0.8, -0.35};
  for (SensorInfo* s : {&left, &right}) {
    s->min_azimuth = -0.74;
    s->max_azimuth = 0.74;
    s->max_range = 200.0;
  }
  return {left, right};
}

}  // namespace shapetrack::tracker::testing
