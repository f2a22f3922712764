#include "shapetrack/sim/recorder.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "shapetrack/tracker/io.h"

namespace shapetrack::sim {
using tracker::FormatFixed;

namespace {
nlohmann::ordered_json PolygonJson(const tracker::Polygon& p) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& v : p) a.push_back({std::stod(FormatFixed(v.x(), 6)), std::stod(FormatFixed(v.y(), 6))});
  return a;
}

nlohmann::ordered_json ObjectJson(const ObjectInfo& o) {
  nlohmann::ordered_json j;
  j["polygon"] = PolygonJson(o.polygon);
  j["height"] = {o.z_min, o.z_max};
  j["kind"] = o.kind;
  j["static"] = o.is_static;
  j["appear"] = o.appear;
  j["disappear"] = std::isfinite(o.disappear) ? nlohmann::ordered_json(o.disappear) : nlohmann::ordered_json(nullptr);
  nlohmann::ordered_json parts = nlohmann::ordered_json::array();
  for (const ShapePart& p : o.parts) parts.push_back({{"polygon", PolygonJson(p.polygon)}, {"height", {p.z_min, p.z_max}}});
  j["parts"] = parts;
  return j;
}
}  // namespace

SimulationRecorder::SimulationRecorder(const Simulation& sim, const ScenarioSpec& spec)
    : objects_(sim.Objects()), ego_(sim.Ego()), scenario_yaml_(ResolvedYaml(spec)) {
  scans_ = "time,sensor,layer,azimuth,range,x,y,label,true_x,true_y\n";
  truth_ = "time,object,x,y,yaw,vx,vy,yaw_rate,cog_x,cog_y\n";
  ego_rows_ = "time,speed,yaw_rate\n";
}

void SimulationRecorder::Add(const SimFrame& f) {
  for (std::size_t s = 0; s < f.scans.size(); ++s) {
    const auto& pts = f.scans[s].points;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto& p = pts[i];
      const auto& t = f.point_truth[s][i];
      scans_ += FormatFixed(p.time, 6) + ',' + std::to_string(p.sensor) + ',' + std::to_string(p.layer) + ',' +
                FormatFixed(p.azimuth, 6) + ',' + FormatFixed(p.range, 4) + ',' + FormatFixed(p.p_vehicle.x(), 4) +
                ',' + FormatFixed(p.p_vehicle.y(), 4) + ',' + tracker::CsvEscape(t.label) + ',' +
                FormatFixed(t.true_world.x(), 4) + ',' + FormatFixed(t.true_world.y(), 4) + '\n';
    }
  }
  for (const TruthState& t : f.truth) {
    if (!t.present) continue;
    truth_ += FormatFixed(t.time, 6) + ',' + tracker::CsvEscape(t.object) + ',' + FormatFixed(t.world_T_object.x, 6) +
              ',' + FormatFixed(t.world_T_object.y, 6) + ',' + FormatFixed(t.world_T_object.yaw, 6) + ',' +
              FormatFixed(t.velocity.x(), 6) + ',' + FormatFixed(t.velocity.y(), 6) + ',' +
              FormatFixed(t.yaw_rate, 6) + ',' + FormatFixed(t.cog_world.x(), 6) + ',' +
              FormatFixed(t.cog_world.y(), 6) + '\n';
  }
  // One row per scan, stamped with the end of the interval it covers.
  ego_rows_ += FormatFixed(f.ego.end_time, 6) + ',' + FormatFixed(f.ego.speed, 6) + ',' +
               FormatFixed(f.ego.yaw_rate, 6) + '\n';
}

std::string SimulationRecorder::ScansCsv() const { return scans_; }
std::string SimulationRecorder::TruthCsv() const { return truth_; }
std::string SimulationRecorder::EgoCsv() const { return ego_rows_; }
std::string SimulationRecorder::ScenarioYaml() const { return scenario_yaml_; }

std::string SimulationRecorder::ObjectsJson() const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["ego"] = ObjectJson(ego_);
  for (const ObjectInfo& o : objects_) j[o.id] = ObjectJson(o);
  return j.dump(2) + "\n";
}

void SimulationRecorder::Write(const std::string& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create folder '" + dir + "': " + ec.message());
  tracker::WriteFileAtomic(dir + "/scans.csv", scans_);
  tracker::WriteFileAtomic(dir + "/truth.csv", truth_);
  tracker::WriteFileAtomic(dir + "/ego.csv", ego_rows_);
  tracker::WriteFileAtomic(dir + "/objects.json", ObjectsJson());
  tracker::WriteFileAtomic(dir + "/scenario.yaml", scenario_yaml_);
}

void SimulateToFolder(const ScenarioSpec& spec, uint64_t seed, const std::string& dir) {
  Simulation sim(spec, seed);
  SimulationRecorder rec(sim, spec);
  SimFrame frame;
  while (!sim.Done()) {
    sim.StepInto(&frame);
    rec.Add(frame);
  }
  rec.Write(dir);
}

}  // namespace shapetrack::sim
