// Writers of the run-folder files the harness adds (docs/outputs.md): tracks.csv, shapes.csv,
// grids.jsonl, and the JSON form of metric maps (NaN as null).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "shapetrack/eval/metrics.h"
#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::eval {

/// Accumulates one row set per track estimate; everything is mapped to the world frame.
class TrackWriter {
 public:
  /// `object` is the matched truth id or empty. Adds a tracks.csv row, the hull's shapes.csv
  /// rows and, if `with_grid` and the estimate has one, a grids.jsonl line.
  void AddEstimate(const std::string& tracker, const std::string& object,
                   const tracker::TrackEstimate& estimate, const tracker::Pose2& world_T_vehicle,
                   bool with_grid);
  /// Writes tracks.csv, shapes.csv and (if any grid was added or with_grid was ever set)
  /// grids.jsonl into `dir`, each atomically.
  void Write(const std::string& dir) const;

  const std::string& tracks_csv() const { return tracks_; }
  const std::string& shapes_csv() const { return shapes_; }
  const std::string& grids_jsonl() const { return grids_; }

  static const char* kTracksHeader;
  static const char* kShapesHeader;

 private:
  std::string tracks_ = kTracksHeader;
  std::string shapes_ = kShapesHeader;
  std::string grids_;
  bool grids_enabled_ = false;
};

/// "p" of grids.jsonl: two lowercase hex digits per cell, round(P * 255), row-major.
std::string EncodeGridHex(const tracker::GridShape& grid);

/// run.json "sensors": id, x, y, z (mount height), yaw, pitch, min_azimuth, max_azimuth,
/// max_range, range_sigma, azimuth_sigma, layer_elevation (vehicle frame, m, rad).
nlohmann::ordered_json SensorsToJson(const std::vector<tracker::SensorInfo>& sensors);
/// Inverse of SensorsToJson; missing optional keys keep SensorInfo's defaults (only id is
/// required). Throws io::InputError(file, 0, "sensors[i].key: message").
std::vector<tracker::SensorInfo> SensorsFromJson(const nlohmann::json& sensors, const std::string& file);

/// Metric map as an ordered JSON object; non-finite values become null.
nlohmann::ordered_json MetricsToJson(const MetricMap& metrics);
/// Inverse of MetricsToJson (null -> NaN). Throws std::invalid_argument on a non-number.
MetricMap MetricsFromJson(const nlohmann::json& j);

}  // namespace shapetrack::eval
