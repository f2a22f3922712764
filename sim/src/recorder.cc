#include "shapetrack/sim/recorder.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <system_error>
#include <filesystem>
#include <stdexcept>

#include "shapetrack/io/csv.h"

namespace shapetrack::sim {
using io::FormatFixed;

namespace {
// Appends io::FormatFixed(value, decimals) without a temporary string: std::to_chars in
// fixed notation is correctly rounded like printf("%.*f"); same "-0" and nan/inf rules.
void AppendFixed(std::string& out, double value, int decimals) {
  if (std::isnan(value)) { out += "nan"; return; }
  if (std::isinf(value)) { out += value > 0 ? "inf" : "-inf"; return; }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  if (res.ec != std::errc()) {
    out += FormatFixed(value, decimals);
    return;
  }
  const char* begin = buf;
  if (buf[0] == '-') {
    bool all_zero = true;
    for (const char* p = buf + 1; p < res.ptr; ++p) if (*p != '0' && *p != '.') all_zero = false;
    if (all_zero) begin = buf + 1;
  }
  out.append(begin, static_cast<std::size_t>(res.ptr - begin));
}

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
  visibility_ = "time,object,sensor,points,in_fov,visible_fraction\n";
}

void SimulationRecorder::Add(const SimFrame& f) {
  for (std::size_t s = 0; s < f.scans.size(); ++s) {
    const auto& pts = f.scans[s].points;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto& p = pts[i];
      const auto& t = f.point_truth[s][i];
      AppendFixed(scans_, p.time, 6);
      scans_ += ',';
      scans_ += std::to_string(p.sensor);
      scans_ += ',';
      scans_ += std::to_string(p.layer);
      scans_ += ',';
      AppendFixed(scans_, p.azimuth, 6);
      scans_ += ',';
      AppendFixed(scans_, p.range, 4);
      scans_ += ',';
      AppendFixed(scans_, p.p_vehicle.x(), 4);
      scans_ += ',';
      AppendFixed(scans_, p.p_vehicle.y(), 4);
      scans_ += ',';
      scans_ += io::CsvEscape(t.label);
      scans_ += ',';
      AppendFixed(scans_, t.true_world.x(), 4);
      scans_ += ',';
      AppendFixed(scans_, t.true_world.y(), 4);
      scans_ += '\n';
    }
  }
  for (const TruthState& t : f.truth) {
    if (!t.present) continue;
    const double v[] = {t.world_T_object.x, t.world_T_object.y, t.world_T_object.yaw, t.velocity.x(),
                        t.velocity.y(), t.yaw_rate, t.cog_world.x(), t.cog_world.y()};
    AppendFixed(truth_, t.time, 6);
    truth_ += ',';
    truth_ += io::CsvEscape(t.object);
    for (double x : v) {
      truth_ += ',';
      AppendFixed(truth_, x, 6);
    }
    truth_ += '\n';
  }
  for (const ObjectScanStats& st : f.stats) {
    AppendFixed(visibility_, f.start_time, 6);
    visibility_ += ',';
    visibility_ += io::CsvEscape(st.object);
    visibility_ += ',' + std::to_string(st.sensor) + ',' + std::to_string(st.points) + ',' + (st.in_fov ? "1" : "0") + ',';
    AppendFixed(visibility_, st.visible_fraction, 4);
    visibility_ += '\n';
  }
  // One row per scan, stamped with the end of the interval it covers.
  AppendFixed(ego_rows_, f.ego.end_time, 6);
  ego_rows_ += ',';
  AppendFixed(ego_rows_, f.ego.speed, 6);
  ego_rows_ += ',';
  AppendFixed(ego_rows_, f.ego.yaw_rate, 6);
  ego_rows_ += '\n';
}

std::string SimulationRecorder::ScansCsv() const { return scans_; }
std::string SimulationRecorder::TruthCsv() const { return truth_; }
std::string SimulationRecorder::EgoCsv() const { return ego_rows_; }
std::string SimulationRecorder::ScenarioYaml() const { return scenario_yaml_; }
std::string SimulationRecorder::VisibilityCsv() const { return visibility_; }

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
  io::WriteFileAtomic(dir + "/scans.csv", scans_);
  io::WriteFileAtomic(dir + "/truth.csv", truth_);
  io::WriteFileAtomic(dir + "/ego.csv", ego_rows_);
  io::WriteFileAtomic(dir + "/objects.json", ObjectsJson());
  io::WriteFileAtomic(dir + "/visibility.csv", visibility_);
  io::WriteFileAtomic(dir + "/scenario.yaml", scenario_yaml_);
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
