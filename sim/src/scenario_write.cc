// The resolved-YAML writer: a scenario with every default filled in, which the loader
// (scenario_read.cc) reads back to the same ScenarioSpec.
#include "shapetrack/sim/scenario.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "scenario_units.h"

namespace shapetrack::sim {
using internal::kDeg;
using tracker::Polygon;

namespace {

std::string D(double v) {  // shortest text that reads back as the same double
  char buf[64];
  for (int prec : {15, 16, 17}) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}
// Degrees text that converts back (x kDeg, as the loader does) to exactly `rad`.
std::string Deg(double rad) {
  char buf[64];
  for (int prec : {15, 16, 17}) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, rad / kDeg);
    if (std::strtod(buf, nullptr) * kDeg == rad) break;
  }
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') { out += '\\'; out += static_cast<char>(c); }
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\x%02x", c); out += b; }
    else out += static_cast<char>(c);
  }
  return out + "\"";
}

std::string PolygonYaml(const Polygon& p) {
  std::string s = "[";
  for (std::size_t i = 0; i < p.size(); ++i) s += (i ? ", [" : "[") + D(p[i].x()) + ", " + D(p[i].y()) + "]";
  return s + "]";
}

std::string MaterialYaml(const Material& m) {
  return "{name: " + Quote(m.name) + ", remission: " + D(m.remission) + ", transmission: " + D(m.transmission) +
         ", retro_gain: " + D(m.retro_gain) + "}";
}

const char* SideName(Side s) {
  switch (s) {
    case Side::kFront: return "front";
    case Side::kRear: return "rear";
    case Side::kLeft: return "left";
    case Side::kRight: return "right";
    default: return "any";
  }
}

void ShapeYaml(std::ostringstream& o, const ShapeSpec& shape, const std::string& ind) {
  o << ind << "shape:\n" << ind << "  parts:\n";
  for (const ShapePart& part : shape.parts) {
    o << ind << "    - polygon: " << PolygonYaml(part.polygon) << "\n";
    o << ind << "      height: [" << D(part.z_min) << ", " << D(part.z_max) << "]\n";
    o << ind << "      material: " << MaterialYaml(part.material) << "\n";
    if (!part.rules.empty()) {
      o << ind << "      surfaces:\n";
      for (const SurfaceRule& r : part.rules) {
        o << ind << "        - {";
        if (r.z_min != 0.0 || r.z_max != SurfaceRule{}.z_max) o << "z: [" << D(r.z_min) << ", " << D(r.z_max) << "], ";
        o << "side: " << SideName(r.side) << ", material: " << MaterialYaml(r.material) << "}\n";
      }
    }
  }
}

void MotionYaml(std::ostringstream& o, const MotionSpec& m, const std::string& ind) {
  o << ind << "motion:\n";
  if (m.kind == MotionSpec::Kind::kSegments) {
    o << ind << "  start: {x: " << D(m.start.x) << ", y: " << D(m.start.y) << ", yaw_deg: " << Deg(m.start.yaw)
      << ", speed: " << D(m.start_speed) << "}\n";
    if (m.segments.empty()) {
      o << ind << "  segments: []\n";
    } else {
      o << ind << "  segments:\n";
      for (const MotionSegment& seg : m.segments) {
        o << ind << "    - {duration: " << D(seg.duration);
        if (seg.set_speed) o << ", speed: " << D(*seg.set_speed);
        o << ", acceleration: " << D(seg.acceleration) << ", yaw_rate_deg: " << Deg(seg.yaw_rate) << "}\n";
      }
    }
  } else {
    o << ind << "  waypoints:\n";
    for (const Waypoint& w : m.waypoints) {
      o << ind << "    - {x: " << D(w.position.x()) << ", y: " << D(w.position.y()) << ", speed: " << D(w.speed) << "}\n";
    }
    o << ind << "  corner_radius: " << D(m.corner_radius) << "\n";
  }
}

void ObjectYaml(std::ostringstream& o, const ObjectSpec& obj) {
  o << "  - id: " << Quote(obj.id) << "\n";
  o << "    kind: " << Quote(obj.kind) << "\n";
  ShapeYaml(o, obj.shape, "    ");
  o << "    appear: " << D(obj.appear) << "\n";
  if (std::isfinite(obj.disappear)) o << "    disappear: " << D(obj.disappear) << "\n";
  if (obj.is_static) {
    o << "    pose: {x: " << D(obj.motion.start.x) << ", y: " << D(obj.motion.start.y)
      << ", yaw_deg: " << Deg(obj.motion.start.yaw) << "}\n";
  } else {
    MotionYaml(o, obj.motion, "    ");
  }
}

std::string RangeYaml(const Range& r, double scale = 1.0) { return "[" + D(r.lo / scale) + ", " + D(r.hi / scale) + "]"; }

// The LD-MRS's scan pattern: step, FlexRes sectors, the layers with their azimuth intervals.
void LdmrsScanYaml(std::ostringstream& so, const SensorSpec& x) {
  so << "    step_deg: " << Deg(x.angular_step) << "\n";
  if (!x.flexres.empty()) {
    so << "    flexres:\n";
    for (const ResolutionSector& sec : x.flexres) {
      so << "      - {start_deg: " << Deg(sec.start) << ", step_deg: " << Deg(sec.step) << "}\n";
    }
  }
  so << "    layers:\n";
  for (const LayerSpec& l : x.layers) {
    so << "      - {elevation_deg: " << Deg(l.elevation) << ", min_azimuth_deg: " << Deg(l.min_azimuth)
       << ", max_azimuth_deg: " << Deg(l.max_azimuth) << "}\n";
  }
}

// A generic lidar's: FOV (its layers share one, centred on the mount yaw), beams or step, elevations.
void GenericScanYaml(std::ostringstream& so, const SensorSpec& x) {
  const double fov = x.layers.empty() ? 0.0 : x.layers.front().max_azimuth - x.layers.front().min_azimuth;
  so << "    fov_deg: " << Deg(fov) << "\n";
  if (x.beams > 0) so << "    beams: " << x.beams << "\n";
  else so << "    step_deg: " << Deg(x.angular_step) << "\n";
  so << "    elevations_deg: [";
  for (std::size_t i = 0; i < x.layers.size(); ++i) so << (i ? ", " : "") << Deg(x.layers[i].elevation);
  so << "]\n";
}

}  // namespace

std::string ResolvedYaml(const ScenarioSpec& s) {
  std::ostringstream o;
  o << "# Resolved scenario: every default filled in; `shapetrack simulate` on this file reproduces the run.\n";
  o << "name: " << Quote(s.name) << "\n";
  o << "description: " << Quote(s.description) << "\n";
  o << "duration: " << D(s.duration) << "\n";
  o << "physics_dt: " << D(s.physics_dt) << "\n";
  o << "ego:\n  kind: " << Quote(s.ego.kind) << "\n";
  ShapeYaml(o, s.ego.shape, "  ");
  MotionYaml(o, s.ego.motion, "  ");
  bool any_moving = false, any_static = false;
  for (const auto& obj : s.objects) (obj.is_static ? any_static : any_moving) = true;
  o << "objects:" << (any_moving ? "\n" : " []\n");
  for (const auto& obj : s.objects) if (!obj.is_static) ObjectYaml(o, obj);
  o << "statics:" << (any_static ? "\n" : " []\n");
  for (const auto& obj : s.objects) if (obj.is_static) ObjectYaml(o, obj);
  o << "sensors:\n";
  const std::string head = o.str();
  std::ostringstream so;
  for (const SensorSpec& x : s.sensors) {
    so << "  - x: " << D(x.mount.x) << "\n    y: " << D(x.mount.y) << "\n    z: " << D(x.z)
       << "\n    yaw_deg: " << Deg(x.mount.yaw) << "\n    pitch_deg: " << Deg(x.pitch)
       << "\n    frequency_hz: " << D(x.frequency) << "\n";
    if (x.model == "generic") GenericScanYaml(so, x); else LdmrsScanYaml(so, x);
    so << "    min_range: " << D(x.min_range) << "\n    max_range: " << D(x.max_range)
       << "\n    range_resolution: " << D(x.range_resolution) << "\n    range_sigma: " << D(x.range_sigma)
       << "\n    azimuth_jitter_deg: " << Deg(x.azimuth_jitter) << "\n    dropout_rate: " << D(x.dropout_rate)
       << "\n    incidence_onset_deg: " << Deg(x.incidence_onset) << "\n    incidence_max_deg: " << Deg(x.incidence_max)
       << "\n    ground: " << (x.ground ? "true" : "false") << "\n    ground_dropout_rate: " << D(x.ground_dropout_rate)
       << "\n    clutter_rate: " << D(x.clutter_rate) << "\n    clutter_max_range: " << D(x.clutter_max_range)
       << "\n    model: " << Quote(x.model) << "\n";
    if (x.model != "generic" && (x.model != "ideal" || !(x.physics == LdmrsPhysics{}))) {
      const LdmrsPhysics& p = x.physics;
      so << "    physics: {divergence_v_deg: " << Deg(p.divergence_v) << ", divergence_h_deg: " << Deg(p.divergence_h)
         << ", subrays_v: " << p.subrays_v << ", subrays_h: " << p.subrays_h << ", range_10pct: " << D(p.range_10)
         << ", detection_spread: " << D(p.detection_spread) << ", echo_separation: " << D(p.echo_separation)
         << ", pulse_width: " << D(p.pulse_width) << ", max_echoes: " << p.max_echoes
         << ", ground_remission: " << D(p.ground_remission) << ", interlaced: " << (p.interlaced ? "true" : "false")
         << "}\n";
    }
  }
  std::ostringstream tail;
  tail << "ego_noise: {speed_sigma: " << D(s.ego_noise.speed_sigma) << ", yaw_rate_sigma_deg: "
       << Deg(s.ego_noise.yaw_rate_sigma) << ", speed_bias: " << D(s.ego_noise.speed_bias)
       << ", yaw_rate_bias_deg: " << Deg(s.ego_noise.yaw_rate_bias) << "}\n";
  const auto& P = s.perturbations;
  if (!P.Empty()) {
    tail << "perturbations:\n";
    if (P.speed_scale) tail << "  speed_scale: " << RangeYaml(*P.speed_scale) << "\n";
    if (P.ego_speed_scale) tail << "  ego_speed_scale: " << RangeYaml(*P.ego_speed_scale) << "\n";
    if (P.longitudinal_offset) tail << "  longitudinal_offset: " << RangeYaml(*P.longitudinal_offset) << "\n";
    if (P.lateral_offset) tail << "  lateral_offset: " << RangeYaml(*P.lateral_offset) << "\n";
    if (P.yaw_offset) tail << "  yaw_offset_deg: " << RangeYaml(*P.yaw_offset, kDeg) << "\n";
    if (P.range_sigma) tail << "  range_sigma: " << RangeYaml(*P.range_sigma) << "\n";
  }
  if (!(s.weather == Weather{})) {
    const Weather& w = s.weather;
    tail << "weather: {rain_rate: " << D(w.rain_rate) << ", fog_visibility: " << D(w.fog_visibility)
         << ", drop_remission: " << D(w.drop_remission) << ", beam_aperture: " << D(w.beam_aperture) << "}\n";
  }
  if (!s.lanes.empty()) {
    tail << "lanes:\n";
    for (const LaneSpec& l : s.lanes) {
      tail << "  - {from: [" << D(l.from.x()) << ", " << D(l.from.y()) << "], to: [" << D(l.to.x()) << ", "
           << D(l.to.y()) << "], width: " << D(l.width) << "}\n";
    }
  }
  return head + so.str() + tail.str();
}

}  // namespace shapetrack::sim
