// The perturbation sampler: draws one concrete scenario from a scenario's perturbation ranges.
#include "shapetrack/sim/scenario.h"

#include <cmath>
#include <random>

#include "shapetrack/tracker/common/random.h"

namespace shapetrack::sim {
using tracker::Vec2;

ScenarioSpec ApplyPerturbations(const ScenarioSpec& spec, uint64_t seed) {
  const PerturbationSpec& P = spec.perturbations;
  if (P.Empty()) return spec;
  ScenarioSpec out = spec;
  tracker::Rng rng(tracker::DeriveSeed(seed, "perturbations"));
  auto draw = [&](const std::optional<Range>& r, double none) {
    if (!r) return none;
    return r->hi > r->lo ? rng.Uniform(r->lo, r->hi) : r->lo;
  };
  auto scale_motion = [](MotionSpec& m, double k) {
    m.start_speed *= k;
    for (auto& seg : m.segments) {
      if (seg.set_speed) *seg.set_speed *= k;
      seg.acceleration *= k;
    }
    for (auto& w : m.waypoints) w.speed *= k;
  };
  // Draws happen in a fixed order for every object (whether or not a range is set), so adding
  // one range never shifts the others.
  const double ego_k = draw(P.ego_speed_scale, 1.0);
  scale_motion(out.ego.motion, ego_k);
  for (ObjectSpec& o : out.objects) {
    const double k = draw(P.speed_scale, 1.0);
    const double dlon = draw(P.longitudinal_offset, 0.0);
    const double dlat = draw(P.lateral_offset, 0.0);
    const double dyaw = draw(P.yaw_offset, 0.0);
    if (o.is_static) continue;
    scale_motion(o.motion, k);
    MotionSpec& m = o.motion;
    double heading = m.start.yaw;
    if (m.kind == MotionSpec::Kind::kWaypoints) {
      const Vec2 d = m.waypoints[1].position - m.waypoints[0].position;
      heading = std::atan2(d.y(), d.x());
    }
    const Vec2 shift = tracker::Rotate(Vec2(dlon, dlat), heading);
    if (m.kind == MotionSpec::Kind::kSegments) {
      m.start.x += shift.x();
      m.start.y += shift.y();
      m.start.yaw = tracker::WrapAngle(m.start.yaw + dyaw);
    } else {
      for (auto& w : m.waypoints) w.position += shift;
    }
  }
  const double sigma = draw(P.range_sigma, -1.0);
  if (P.range_sigma) for (SensorSpec& s : out.sensors) s.range_sigma = sigma;
  out.perturbations = PerturbationSpec{};  // the drawn scenario reproduces itself
  return out;
}

}  // namespace shapetrack::sim
