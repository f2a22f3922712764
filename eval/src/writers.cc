#include "shapetrack/eval/writers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shapetrack/tracker/io.h"

namespace shapetrack::eval {
using tracker::FormatFixed;

const char* TrackWriter::kTracksHeader =
    "time,tracker,track,object,x,y,yaw,v,yaw_rate,vx,vy,anchor_x,anchor_y\n";
const char* TrackWriter::kShapesHeader = "time,tracker,track,vertex,x,y\n";

void TrackWriter::AddEstimate(const std::string& tracker, const std::string& object,
                              const tracker::TrackEstimate& est,
                              const tracker::Pose2& world_T_vehicle, bool with_grid) {
  const std::string time = FormatFixed(est.time, 6);
  const std::string head = time + "," + tracker::CsvEscape(tracker) + "," + std::to_string(est.track);
  const tracker::Vec2 ref = world_T_vehicle * est.reference;
  const tracker::Vec2 anchor = world_T_vehicle * est.anchor;
  const tracker::Vec2 vel = tracker::Rotate(est.velocity, world_T_vehicle.yaw);
  tracks_ += head + "," + tracker::CsvEscape(object) + "," + FormatFixed(ref.x(), 4) + "," +
             FormatFixed(ref.y(), 4) + "," +
             FormatFixed(tracker::WrapAngle(world_T_vehicle.yaw + est.yaw), 6) + "," +
             FormatFixed(est.speed, 4) + "," + FormatFixed(est.yaw_rate, 6) + "," +
             FormatFixed(vel.x(), 4) + "," + FormatFixed(vel.y(), 4) + "," +
             FormatFixed(anchor.x(), 4) + "," + FormatFixed(anchor.y(), 4) + "\n";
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
  tracker::WriteFileAtomic(dir + "/tracks.csv", tracks_);
  tracker::WriteFileAtomic(dir + "/shapes.csv", shapes_);
  if (grids_enabled_) tracker::WriteFileAtomic(dir + "/grids.jsonl", grids_);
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
