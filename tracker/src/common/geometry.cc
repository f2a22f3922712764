#include "shapetrack/tracker/common/geometry.h"

#include <cmath>

namespace shapetrack::tracker {

double WrapAngle(double angle) {
  if (!std::isfinite(angle)) return angle;
  double a = std::fmod(angle + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Eigen::Matrix2d Pose2::Rotation() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

Vec2 Rotate(const Vec2& v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

Polygon TransformPolygon(const Pose2& a_T_b, const Polygon& polygon_b) {
  Polygon out;
  out.reserve(polygon_b.size());
  for (const Vec2& p : polygon_b) out.push_back(a_T_b * p);
  return out;
}

Vec2 Pose2::operator*(const Vec2& p_b) const { return Translation() + Rotate(p_b, yaw); }

Pose2 Pose2::operator*(const Pose2& b_T_c) const {
  const Vec2 t = (*this) * b_T_c.Translation();
  return Pose2{t.x(), t.y(), WrapAngle(yaw + b_T_c.yaw)};
}

Pose2 Pose2::Inverse() const {
  const Vec2 t = Rotate(-Translation(), -yaw);
  return Pose2{t.x(), t.y(), WrapAngle(-yaw)};
}

Pose2 CtrvDelta(double speed, double yaw_rate, double dt) {
  const double dpsi = yaw_rate * dt;
  // sin(dpsi)/omega and (1-cos(dpsi))/omega written with series near 0 so the motion is
  // continuous in omega (no switch between two formulas).
  double sx, sy;
  if (std::abs(dpsi) < 1e-4) {
    const double d2 = dpsi * dpsi;
    sx = dt * (1.0 - d2 / 6.0);
    sy = dt * (dpsi / 2.0 - dpsi * d2 / 24.0);
  } else {
    sx = std::sin(dpsi) / yaw_rate;
    sy = (1.0 - std::cos(dpsi)) / yaw_rate;
  }
  return Pose2{speed * sx, speed * sy, WrapAngle(dpsi)};
}

}  // namespace shapetrack::tracker
