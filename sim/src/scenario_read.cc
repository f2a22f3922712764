// YAML scenario loader: reads every key it knows, rejects unknown and duplicate keys, and
// collects every problem as FILE:LINE:COL: key.path: message (docs/scenarios.md).
// This file reads the top level (ego, objects, statics, sensors, ego noise, perturbations,
// lanes); the parts it shares with the readers of shapes (scenario_read_shape.cc), motion
// (scenario_read_motion.cc) and sensors (scenario_read_sensor.cc) are scenario_read_internal.h.
// The writer (ResolvedYaml) is scenario_write.cc; the perturbation sampler scenario_perturb.cc.
#include "shapetrack/sim/scenario.h"

#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "scenario_read_internal.h"
#include "scenario_units.h"
#include "shapetrack/config/yaml_reader.h"
#include "shapetrack/sim/polygon.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::sim {
using internal::kDeg;
using tracker::Polygon;
using tracker::Pose2;
using tracker::Vec2;

namespace scenario_read {
namespace {

bool ValidId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (unsigned char c : id) {
    if (!(std::isalnum(c) || c == '_' || c == '-' || c == '.')) return false;
  }
  return true;
}

// Reads one object (moving or static) into `out`.
bool ReadObject(Loader& L, const YAML::Node& n, const std::string& path, bool is_static, ObjectSpec* out,
                std::set<std::string>* ids) {
  MapReader m(L, n, path);
  if (!m.ok()) return false;
  ObjectSpec o;
  o.is_static = is_static;
  bool ok = String(L, m, "id", &o.id, true);
  if (ok) {
    if (!ValidId(o.id)) {
      L.Error(m.Get("id"), m.Sub("id"), "id must be 1-64 characters of [A-Za-z0-9_.-]");
      ok = false;
    } else if (o.id == "ego" || o.id == "ground" || o.id == "clutter" || o.id == "rain") {
      L.Error(m.Get("id"), m.Sub("id"), "id '" + o.id + "' is reserved");
      ok = false;
    } else if (!ids->insert(o.id).second) {
      L.Error(m.Get("id"), m.Sub("id"), "duplicate object id '" + o.id + "'");
      ok = false;
    }
  }
  std::string template_name;
  if (!m.Has("shape")) {
    L.Error(n, path, "missing required key 'shape'");
    ok = false;
  } else {
    ok = ReadShape(L, m.Get("shape"), m.Sub("shape"), &o.shape, &template_name) && ok;
  }
  o.kind = is_static ? "static" : (template_name.empty() ? "object" : template_name);
  ok = String(L, m, "kind", &o.kind) && ok;
  ok = Number(L, m, "appear", &o.appear, AtLeast(0)) && ok;
  if (m.Has("disappear")) {
    ok = Number(L, m, "disappear", &o.disappear, AtLeast(0)) && ok;
    if (ok && !(o.disappear > o.appear)) {
      L.Error(m.Get("disappear"), m.Sub("disappear"), "disappear must be later than appear");
      ok = false;
    }
  } else {
    m.Get("disappear");
  }
  if (is_static) {
    MapReader p(L, m.Get("pose"), m.Sub("pose"), /*required_map=*/m.Has("pose"));  // absent: reported below
    if (!m.Has("pose")) {
      L.Error(n, path, "missing required key 'pose'");
      ok = false;
    } else if (p.ok()) {
      ok = Number(L, p, "x", &o.motion.start.x, Between(-1e4, 1e4), 1.0, true) && ok;
      ok = Number(L, p, "y", &o.motion.start.y, Between(-1e4, 1e4), 1.0, true) && ok;
      double yaw = 0;
      ok = Number(L, p, "yaw_deg", &yaw, Between(-360, 360), kDeg) && ok;
      o.motion.start.yaw = tracker::WrapAngle(yaw);
      p.Finish();
    } else {
      ok = false;
    }
  } else {
    if (!m.Has("motion")) {
      L.Error(n, path, "missing required key 'motion'");
      ok = false;
    } else {
      ok = ReadMotion(L, m.Get("motion"), m.Sub("motion"), &o.motion) && ok;
    }
  }
  m.Finish();
  if (ok) *out = o;
  return ok;
}

// World-frame outline pieces of a body at t = 0.
std::vector<Polygon> FootprintAtStart(const ObjectSpec& o) {
  Pose2 pose = o.motion.start;
  if (o.motion.kind == MotionSpec::Kind::kWaypoints && o.motion.waypoints.size() >= 2) {
    const Vec2 a = o.motion.waypoints[0].position, b = o.motion.waypoints[1].position;
    pose = Pose2{a.x(), a.y(), std::atan2(b.y() - a.y(), b.x() - a.x())};
  }
  std::vector<Polygon> out;
  for (const ShapePart& part : o.shape.parts) {
    Polygon w;
    for (const Vec2& v : part.polygon) w.push_back(pose * v);
    out.push_back(std::move(w));
  }
  return out;
}

// Warns about each pair of bodies (objects, statics, ego) present at t = 0 whose outlines
// overlap by more than a sliver (touching is fine).
void WarnOverlapsAtStart(Loader& L, const ScenarioSpec& s,
                         const std::vector<std::pair<YAML::Node, std::string>>& nodes) {
  try {
    std::vector<const ObjectSpec*> bodies{&s.ego};
    std::vector<std::vector<Polygon>> prints{FootprintAtStart(s.ego)};
    for (const ObjectSpec& o : s.objects) {
      bodies.push_back(&o);
      prints.push_back(o.appear <= 0.0 ? FootprintAtStart(o) : std::vector<Polygon>{});
    }
    for (std::size_t j = 1; j < bodies.size(); ++j) {
      for (std::size_t i = 0; i < j; ++i) {
        double area = 0.0;
        for (const Polygon& a : prints[i]) {
          for (const Polygon& b : prints[j]) area += OverlapArea(a, b);
        }
        if (area > 1e-4) {
          L.Warn(nodes[j - 1].first, nodes[j - 1].second,
                 "'" + bodies[i]->id + "' and '" + bodies[j]->id + "' overlap at t = 0 (" + Num(area) + " m^2)");
        }
      }
    }
  } catch (const std::exception&) {
    // Geometry trouble here only costs a warning; the scenario itself was validated.
  }
}

// ego: {shape, kind, motion} (default: a car at rest at the origin).
bool ReadEgo(Loader& L, MapReader& m, ObjectSpec* ego) {
  ego->id = "ego";
  ego->kind = "car";
  ego->shape = ShapeTemplate("car");
  ego->motion.kind = MotionSpec::Kind::kSegments;
  if (!m.Has("ego")) {
    m.Get("ego");
    return true;
  }
  MapReader e(L, m.Get("ego"), "ego");
  if (!e.ok()) return false;
  bool ok = true;
  std::string tname;
  if (e.Has("shape")) {
    ok = ReadShape(L, e.Get("shape"), "ego.shape", &ego->shape, &tname) && ok;
    if (!tname.empty()) ego->kind = tname;
  }
  ok = String(L, e, "kind", &ego->kind) && ok;
  if (e.Has("motion")) ok = ReadMotion(L, e.Get("motion"), "ego.motion", &ego->motion) && ok;
  e.Finish();
  return ok;
}

// objects and statics, one id space; `nodes` gets each object's node and path (for warnings).
bool ReadBodies(Loader& L, MapReader& m, ScenarioSpec* s, std::vector<std::pair<YAML::Node, std::string>>* nodes) {
  bool ok = true;
  std::set<std::string> ids;
  ForEachItem(L, m.Get("objects"), "objects", [&](const YAML::Node& n, const std::string& p, std::size_t) {
    ObjectSpec o;
    if (ReadObject(L, n, p, false, &o, &ids)) { s->objects.push_back(o); nodes->emplace_back(n, p); } else ok = false;
  });
  ForEachItem(L, m.Get("statics"), "statics", [&](const YAML::Node& n, const std::string& p, std::size_t) {
    ObjectSpec o;
    if (ReadObject(L, n, p, true, &o, &ids)) { s->objects.push_back(o); nodes->emplace_back(n, p); } else ok = false;
  });
  return ok;
}

// A sensor_defaults key of one model's only is left to the sensors of that model: say so where
// no sensor has that model (a warning: the file is valid, the key does nothing).
void WarnDefaultsOfNoSensor(Loader& L, MapReader& defaults, const std::vector<SensorSpec>& sensors) {
  bool generic = false, ldmrs = false;
  for (const SensorSpec& x : sensors) (x.model == "generic" ? generic : ldmrs) = true;
  const auto warn = [&](const char* key, const std::string& model) {
    if (defaults.Has(key)) {
      L.Warn(defaults.Get(key), defaults.Sub(key), "applies only with model " + model + ", and no sensor has it: ignored");
    }
  };
  if (!generic) for (const char* key : {"fov_deg", "beams", "elevations_deg"}) warn(key, "generic");
  if (!ldmrs) for (const char* key : {"flexres", "mirrored", "layers", "physics"}) warn(key, "ldmrs or ideal");
}

// sensors (default: the LD-MRS pair) over sensor_defaults; one scan frequency for all.
bool ReadSensors(Loader& L, MapReader& m, ScenarioSpec* s) {
  bool ok = true;
  std::optional<MapReader> defaults;
  if (m.Has("sensor_defaults")) {
    defaults.emplace(L, m.Get("sensor_defaults"), "sensor_defaults");
    if (!defaults->ok()) { ok = false; defaults.reset(); }
  } else {
    m.Get("sensor_defaults");
  }
  if (m.Has("sensors")) {
    const YAML::Node sn = m.Get("sensors");
    ForEachItem(L, sn, "sensors", [&](const YAML::Node& n, const std::string& p, std::size_t) {
      MapReader own(L, n, p);
      if (!own.ok()) { ok = false; return; }
      SensorSpec sensor;
      sensor.mount = Pose2{3.6, 0.0, 0.0};
      sensor.layers = DefaultLayers(false);
      ok = ReadSensor(L, &own, defaults ? &*defaults : nullptr, &sensor) && ok;
      own.Finish();
      s->sensors.push_back(sensor);
    });
    if (sn.IsSequence() && sn.size() == 0) {
      L.Error(sn, "sensors", "at least one sensor is needed (omit 'sensors' for the default pair)");
      ok = false;
    }
  } else {
    m.Get("sensors");
    for (SensorSpec sensor : DefaultSensors()) {
      if (defaults) ok = ReadSensor(L, nullptr, &*defaults, &sensor) && ok;
      s->sensors.push_back(sensor);
    }
  }
  if (defaults) WarnDefaultsOfNoSensor(L, *defaults, s->sensors);
  if (defaults) defaults->Finish();
  for (std::size_t i = 1; i < s->sensors.size(); ++i) {
    if (s->sensors[i].frequency != s->sensors[0].frequency) {
      L.Error(m.Get("sensors"), "sensors[" + std::to_string(i) + "].frequency_hz",
              "all sensors must share one scan frequency");
      ok = false;
    }
  }
  return ok;
}

// ego_noise: the noise and bias of the ego motion the trackers get.
bool ReadEgoNoise(Loader& L, MapReader& m, EgoNoiseSpec* noise) {
  if (!m.Has("ego_noise")) {
    m.Get("ego_noise");
    return true;
  }
  MapReader e(L, m.Get("ego_noise"), "ego_noise");
  bool ok = e.ok();
  ok = Number(L, e, "speed_sigma", &noise->speed_sigma, Between(0, 10)) && ok;
  ok = Number(L, e, "yaw_rate_sigma_deg", &noise->yaw_rate_sigma, Between(0, 90), kDeg) && ok;
  ok = Number(L, e, "speed_bias", &noise->speed_bias, Between(-10, 10)) && ok;
  ok = Number(L, e, "yaw_rate_bias_deg", &noise->yaw_rate_bias, Between(-90, 90), kDeg) && ok;
  e.Finish();
  return ok;
}

// perturbations: the ranges a Monte-Carlo batch samples (scenario_perturb.cc).
bool ReadPerturbations(Loader& L, MapReader& m, PerturbationSpec* P) {
  if (!m.Has("perturbations")) {
    m.Get("perturbations");
    return true;
  }
  MapReader p(L, m.Get("perturbations"), "perturbations");
  bool ok = p.ok();
  ok = ReadRange(L, p, "speed_scale", &P->speed_scale, Bounds{0.0, 10.0, true, false}) && ok;
  ok = ReadRange(L, p, "ego_speed_scale", &P->ego_speed_scale, Bounds{0.0, 10.0, true, false}) && ok;
  ok = ReadRange(L, p, "longitudinal_offset", &P->longitudinal_offset, Between(-1000, 1000)) && ok;
  ok = ReadRange(L, p, "lateral_offset", &P->lateral_offset, Between(-100, 100)) && ok;
  ok = ReadRange(L, p, "yaw_offset_deg", &P->yaw_offset, Between(-180, 180), kDeg) && ok;
  ok = ReadRange(L, p, "range_sigma", &P->range_sigma, Between(0, 10)) && ok;
  p.Finish();
  return ok;
}

// weather: rain and fog along every sensor's beams (the ldmrs model; docs/sensor.md, "Weather").
bool ReadWeather(Loader& L, MapReader& m, Weather* w) {
  if (!m.Has("weather")) {
    m.Get("weather");
    return true;
  }
  MapReader r(L, m.Get("weather"), "weather");
  bool ok = r.ok();
  ok = Number(L, r, "rain_rate", &w->rain_rate, Between(0, 300)) && ok;
  ok = Number(L, r, "fog_visibility", &w->fog_visibility, Between(0, 1e5)) && ok;
  ok = Number(L, r, "drop_remission", &w->drop_remission, Between(0, 1)) && ok;
  ok = Number(L, r, "beam_aperture", &w->beam_aperture, Bounds{0.0, 1.0, true, false}) && ok;
  r.Finish();
  return ok;
}

// lanes: [{from, to, width}, ...] (decorative: drawn, no physics).
bool ReadLanes(Loader& L, MapReader& m, std::vector<LaneSpec>* lanes) {
  bool ok = true;
  ForEachItem(L, m.Get("lanes"), "lanes", [&](const YAML::Node& n, const std::string& p, std::size_t) {
    MapReader lr(L, n, p);
    if (!lr.ok()) { ok = false; return; }
    LaneSpec lane;
    bool lok = true;
    if (!lr.Has("from") || !lr.Has("to")) {
      L.Error(n, p, "a lane needs 'from' and 'to'");
      lok = false;
    }
    if (lr.Has("from")) lok = ReadVec2(L, lr.Get("from"), lr.Sub("from"), &lane.from) && lok;
    if (lr.Has("to")) lok = ReadVec2(L, lr.Get("to"), lr.Sub("to"), &lane.to) && lok;
    lr.Allow("from");
    lr.Allow("to");
    lok = Number(L, lr, "width", &lane.width, Bounds{0.0, 100.0, true, false}) && lok;
    lr.Finish();
    if (lok) lanes->push_back(lane); else ok = false;
  });
  return ok;
}

void ParseScenario(Loader& L, const YAML::Node& root, const std::string& default_name, ScenarioSpec* out, bool* ok_out) {
  MapReader m(L, root, "");
  if (!m.ok()) {
    *ok_out = false;
    return;
  }
  ScenarioSpec s;
  bool ok = true;
  s.name = default_name;
  ok = String(L, m, "name", &s.name) && ok;
  ok = String(L, m, "description", &s.description) && ok;
  ok = Number(L, m, "duration", &s.duration, Bounds{0.0, 3600.0, true, false}) && ok;
  ok = Number(L, m, "physics_dt", &s.physics_dt, Bounds{1e-4, 0.02, false, false}) && ok;
  ok = ReadEgo(L, m, &s.ego) && ok;
  std::vector<std::pair<YAML::Node, std::string>> object_nodes;  // parallel to s.objects
  ok = ReadBodies(L, m, &s, &object_nodes) && ok;
  if (ok) WarnOverlapsAtStart(L, s, object_nodes);
  ok = ReadSensors(L, m, &s) && ok;
  ok = ReadEgoNoise(L, m, &s.ego_noise) && ok;
  ok = ReadPerturbations(L, m, &s.perturbations) && ok;
  ok = ReadWeather(L, m, &s.weather) && ok;
  ok = ReadLanes(L, m, &s.lanes) && ok;
  m.Finish();
  *ok_out = ok && L.errors.empty();
  if (*ok_out) *out = s;
}

std::string StemOf(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  const auto dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

}  // namespace
}  // namespace scenario_read

LoadResult LoadScenarioString(const std::string& yaml, const std::string& name) {
  using namespace scenario_read;
  LoadResult result;
  Loader L(name);
  config::ParsedYaml parsed = config::ParseYaml(yaml, name);
  if (parsed.error) {
    result.errors.push_back(*parsed.error);
    return result;
  }
  const YAML::Node root = parsed.root;
  if (!root.IsDefined() || root.IsNull()) {
    L.ErrorAt(YAML::Mark::null_mark(), "", "the scenario is empty");
    result.errors = L.errors;
    return result;
  }
  ScenarioSpec spec;
  bool ok = false;
  try {
    ParseScenario(L, root, StemOf(name), &spec, &ok);
  } catch (const YAML::Exception& e) {
    L.ErrorAt(e.mark, "", std::string("cannot read the scenario: ") + e.msg);
    ok = false;
  }
  result.errors = L.errors;
  result.warnings = L.warnings;
  if (ok && result.errors.empty()) result.scenario = std::move(spec);
  return result;
}

// Scenario files larger than this are refused before reading (see docs/scenarios.md).
constexpr std::uintmax_t kMaxScenarioFileBytes = 8u << 20;

LoadResult LoadScenarioFile(const std::string& path) {
  std::string text;
  if (auto problem = config::ReadYamlText(path, kMaxScenarioFileBytes,
                                            std::to_string(kMaxScenarioFileBytes) + " bytes = 8 MiB", &text)) {
    LoadResult r;
    r.errors.push_back(*problem);
    return r;
  }
  return LoadScenarioString(text, path);
}

}  // namespace shapetrack::sim
