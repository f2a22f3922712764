#include "shapetrack/eval/writers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shapetrack/io/csv.h"

namespace shapetrack::eval {
using io::FormatFixed;

const char* TrackWriter::kTracksHeader =
    "time,tracker,track,object,x,y,yaw,v,yaw_rate,vx,vy,anchor_x,anchor_y,ess,resampled\n";
const char* TrackWriter::kShapesHeader = "time,tracker,track,vertex,x,y\n";

void TrackWriter::AddEstimate(const std::string& tracker, const std::string& object,
                              const tracker::TrackEstimate& est,
                              const tracker::Pose2& world_T_vehicle, bool with_grid) {
  const std::string time = FormatFixed(est.time, 6);
  const std::string head = time + "," + io::CsvEscape(tracker) + "," + std::to_string(est.track);
  const tracker::Vec2 ref = world_T_vehicle * est.reference;
  const tracker::Vec2 anchor = world_T_vehicle * est.anchor;
  const tracker::Vec2 vel = tracker::Rotate(est.velocity, world_T_vehicle.yaw);
  tracks_ += head + "," + io::CsvEscape(object) + "," + FormatFixed(ref.x(), 4) + "," +
             FormatFixed(ref.y(), 4) + "," +
             FormatFixed(tracker::WrapAngle(world_T_vehicle.yaw + est.yaw), 6) + "," +
             FormatFixed(est.speed, 4) + "," + FormatFixed(est.yaw_rate, 6) + "," +
             FormatFixed(vel.x(), 4) + "," + FormatFixed(vel.y(), 4) + "," +
             FormatFixed(anchor.x(), 4) + "," + FormatFixed(anchor.y(), 4) + "," +
             FormatFixed(est.effective_sample_size, 2) + "," + (est.resampled ? "1" : "0") + "\n";
  for (std::size_t i = 0; i < est.hull.size(); ++i) {
    const tracker::Vec2 p = world_T_vehicle * est.hull[i];
    shapes_ += head + "," + std::to_string(i) + "," + FormatFixed(p.x(), 4) + "," +
               FormatFixed(p.y(), 4) + "\n";
  }
  if (with_grid) grids_enabled_ = true;
  if (with_grid && est.has_grid && est.grid.width > 0 && est.grid.height > 0) {
    const tracker::Pose2 world_T_grid = world_T_vehicle * est.grid.vehicle_T_grid;
    nlohmann::ordered_json j;
    j["time"] = est.time;
    j["tracker"] = tracker;
    j["track"] = est.track;
    j["cell_size"] = est.grid.cell_size;
    j["width"] = est.grid.width;
    j["height"] = est.grid.height;
    j["world_T_grid"] = {world_T_grid.x, world_T_grid.y, world_T_grid.yaw};
    j["p"] = EncodeGridHex(est.grid);
    grids_ += j.dump() + "\n";
  }
}

void TrackWriter::Write(const std::string& dir) const {
  io::WriteFileAtomic(dir + "/tracks.csv", tracks_);
  io::WriteFileAtomic(dir + "/shapes.csv", shapes_);
  if (grids_enabled_) io::WriteFileAtomic(dir + "/grids.jsonl", grids_);
}

std::string EncodeGridHex(const tracker::GridShape& grid) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  out.reserve(grid.probability.size() * 2);
  for (float p : grid.probability) {
    const double c = std::isfinite(p) ? std::clamp(static_cast<double>(p), 0.0, 1.0) : 0.5;
    const int v = static_cast<int>(std::lround(c * 255.0));
    out += kHex[v >> 4];
    out += kHex[v & 15];
  }
  return out;
}

nlohmann::ordered_json SensorsToJson(const std::vector<tracker::SensorInfo>& sensors) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const tracker::SensorInfo& s : sensors) {
    nlohmann::ordered_json js;
    js["id"] = s.id;
    js["x"] = s.vehicle_T_sensor.x;
    js["y"] = s.vehicle_T_sensor.y;
    js["z"] = s.mount_height;
    js["yaw"] = s.vehicle_T_sensor.yaw;
    js["pitch"] = s.pitch;
    js["min_azimuth"] = s.min_azimuth;
    js["max_azimuth"] = s.max_azimuth;
    js["max_range"] = s.max_range;
    js["range_sigma"] = s.range_sigma;
    js["azimuth_sigma"] = s.azimuth_sigma;
    js["layer_elevation"] = s.layer_elevation;
    out.push_back(js);
  }
  return out;
}

std::vector<tracker::SensorInfo> SensorsFromJson(const nlohmann::json& sensors, const std::string& file) {
  if (!sensors.is_array()) throw io::InputError(file, 0, "sensors: expected an array");
  std::vector<tracker::SensorInfo> out;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const nlohmann::json& j = sensors[i];
    const std::string where = "sensors[" + std::to_string(i) + "]";
    if (!j.is_object()) throw io::InputError(file, 0, where + ": expected an object");
    tracker::SensorInfo s;
    auto num = [&](const char* key, double& v) {
      if (!j.contains(key)) return;
      if (!j.at(key).is_number())
        throw io::InputError(file, 0, where + "." + key + ": expected a number");
      v = j.at(key).get<double>();
      if (!std::isfinite(v)) throw io::InputError(file, 0, where + "." + key + ": not finite");
    };
    if (!j.contains("id") || !j.at("id").is_number_integer())
      throw io::InputError(file, 0, where + ".id: expected an integer");
    s.id = j.at("id").get<int>();
    num("x", s.vehicle_T_sensor.x);
    num("y", s.vehicle_T_sensor.y);
    num("yaw", s.vehicle_T_sensor.yaw);
    num("z", s.mount_height);
    num("pitch", s.pitch);
    num("min_azimuth", s.min_azimuth);
    num("max_azimuth", s.max_azimuth);
    num("max_range", s.max_range);
    num("range_sigma", s.range_sigma);
    num("azimuth_sigma", s.azimuth_sigma);
    if (j.contains("layer_elevation")) {
      const nlohmann::json& l = j.at("layer_elevation");
      if (!l.is_array()) throw io::InputError(file, 0, where + ".layer_elevation: expected an array");
      s.layer_elevation.clear();
      for (const auto& e : l) {
        if (!e.is_number())
          throw io::InputError(file, 0, where + ".layer_elevation: expected numbers");
        s.layer_elevation.push_back(e.get<double>());
      }
    }
    if (!(s.max_azimuth > s.min_azimuth))
      throw io::InputError(file, 0, where + ": max_azimuth must exceed min_azimuth");
    if (!(s.max_range > 0)) throw io::InputError(file, 0, where + ".max_range: must be > 0");
    for (const auto& o : out)
      if (o.id == s.id)
        throw io::InputError(file, 0, where + ".id: " + std::to_string(s.id) + " given twice");
    out.push_back(s);
  }
  return out;
}

nlohmann::ordered_json MetricsToJson(const MetricMap& metrics) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [name, value] : metrics) {
    if (std::isfinite(value))
      j[name] = value;
    else
      j[name] = nullptr;
  }
  return j;
}

MetricMap MetricsFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("metrics: expected an object");
  MetricMap m;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it->is_null())
      m[it.key()] = std::numeric_limits<double>::quiet_NaN();
    else if (it->is_number())
      m[it.key()] = it->get<double>();
    else
      throw std::invalid_argument("metrics." + it.key() + ": expected a number or null");
  }
  return m;
}

}  // namespace shapetrack::eval
