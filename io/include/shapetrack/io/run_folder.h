// The run-folder format (docs/outputs.md): one writer and one reader per file, and the only
// place where its column names and JSON keys are spelled. sim's recorder, eval's writers and
// readers, render's loader and the tools convert their own types to these records and call
// here.
//
// CSV writers append one row to a text that starts with the file's header (k...CsvHeader);
// numbers are printed with the contract's fixed decimals, so the same values give the same
// bytes. Readers throw InputError: "FILE:LINE: message" for a bad row (a missing column is
// named), "FILE: key.path: message" for JSON. Rows read from a file carry their 1-based line
// (`line`, 0 for records that were not read), for the callers' own checks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "shapetrack/io/files.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::io {

// ---- CSV headers (the contract's columns, in file order) ----------------------------------
inline constexpr const char kScansCsvHeader[] = "time,sensor,layer,azimuth,range,x,y,label,true_x,true_y\n";
/// scans.csv of a run with a multi-echo sensor model (`ldmrs`): the same columns plus the echo
/// read-out (echo, echo_width, flags) and the truth share of the labelled surface.
inline constexpr const char kScansCsvEchoHeader[] =
    "time,sensor,layer,azimuth,range,x,y,label,true_x,true_y,echo,echo_width,flags,share\n";
inline constexpr const char kTruthCsvHeader[] = "time,object,x,y,yaw,vx,vy,yaw_rate,cog_x,cog_y\n";
inline constexpr const char kEgoCsvHeader[] = "time,speed,yaw_rate\n";
inline constexpr const char kVisibilityCsvHeader[] = "time,object,sensor,points,in_fov,visible_fraction\n";
inline constexpr const char kTracksCsvHeader[] =
    "time,tracker,track,object,x,y,yaw,v,yaw_rate,vx,vy,anchor_x,anchor_y,ess,resampled,confirmed,moving,"
    "coasting,scored\n";
inline constexpr const char kShapesCsvHeader[] = "time,tracker,track,vertex,x,y\n";
inline constexpr const char kWarningsCsvHeader[] =
    "time,tracker,track,object,warn,ttc,reference_warn,reference_ttc,actual_collision,actual_ttc\n";

// ---- scans.csv ------------------------------------------------------------------------------
/// One laser return. Reading needs time,sensor,layer,azimuth,range,x,y (any order, other
/// columns ignored: recorded logs); label is empty when its column is absent. The truth columns
/// true_x,true_y are read only `with_truth` (then required), else true_world stays NaN. The
/// echo columns echo,echo_width,flags are optional (files of single-echo runs and older
/// versions have none: echo 0, width 0, flags 0); share likewise (NaN when absent).
struct ScanRow {
  tracker::ScanPoint point;
  std::string label;  ///< object id, "ground" or "clutter"
  tracker::Vec2 true_world = tracker::Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  double share = std::numeric_limits<double>::quiet_NaN();  ///< truth: energy share of `label`
  std::size_t line = 0;
};
/// One row of kScansCsvHeader, or with `echoes` one of kScansCsvEchoHeader.
void AppendScanRow(std::string& csv, const ScanRow& row, bool echoes = false);
std::vector<ScanRow> ReadScansCsv(const std::string& path, bool with_truth = false);
/// ReadScansCsv of a file's text already read (`name` in messages; blank lines are skipped and
/// counted, so a text with the rows of no interest blanked keeps the file's line numbers).
std::vector<ScanRow> ParseScansCsv(const std::string& text, const std::string& name, bool with_truth = false);

// ---- truth.csv ------------------------------------------------------------------------------
struct TruthRow {
  double time = 0.0;
  std::string object;
  tracker::Pose2 world_T_object;
  tracker::Vec2 velocity = tracker::Vec2::Zero();  ///< of the object origin, world, m/s
  double yaw_rate = 0.0;
  tracker::Vec2 cog = tracker::Vec2::Zero();       ///< outline centroid, world
  std::size_t line = 0;
};
void AppendTruthRow(std::string& csv, const TruthRow& row);
/// Also rejects an empty object id.
std::vector<TruthRow> ReadTruthCsv(const std::string& path);

// ---- ego.csv --------------------------------------------------------------------------------
struct EgoRow {
  double time = 0.0;  ///< end of the sweep interval
  double speed = 0.0;
  double yaw_rate = 0.0;
  std::size_t line = 0;
};
void AppendEgoRow(std::string& csv, const EgoRow& row);
std::vector<EgoRow> ReadEgoCsv(const std::string& path);

// ---- visibility.csv -------------------------------------------------------------------------
struct VisibilityRow {
  double time = 0.0;  ///< scan start
  std::string object;
  int sensor = 0;
  int points = 0;
  bool in_fov = false;
  double visible_fraction = 0.0;
  std::size_t line = 0;
};
void AppendVisibilityRow(std::string& csv, const VisibilityRow& row);
std::vector<VisibilityRow> ReadVisibilityCsv(const std::string& path);

// ---- tracks.csv (world frame) ---------------------------------------------------------------
struct TrackRow {
  double time = 0.0;
  std::string tracker;
  int track = -1;
  std::string object;  ///< matched truth id, empty if none
  tracker::Vec2 reference = tracker::Vec2::Zero();
  double yaw = 0.0, speed = 0.0, yaw_rate = 0.0;
  tracker::Vec2 velocity = tracker::Vec2::Zero();
  tracker::Vec2 anchor = tracker::Vec2::Zero();
  double ess = 0.0;        ///< 0 when the column is absent
  bool resampled = false;
  /// The flags (docs/outputs.md, tracks.csv): false in has_flags when a file of an older
  /// version has no such columns (then confirmed/moving/coasting/scored keep these defaults).
  bool has_flags = false;
  bool confirmed = true, moving = true, coasting = false, scored = false;
  std::size_t line = 0;
};
/// Writes the flag columns always (has_flags is not looked at).
void AppendTrackRow(std::string& csv, const TrackRow& row);
/// ess, resampled and the four flags are optional on reading (folders of older versions);
/// the flags are read only if all four columns are there.
std::vector<TrackRow> ReadTracksCsv(const std::string& path);

// ---- shapes.csv -----------------------------------------------------------------------------
struct ShapeRow {
  double time = 0.0;
  std::string tracker;
  int track = -1;
  int vertex = 0;
  tracker::Vec2 point = tracker::Vec2::Zero();  ///< world
  std::size_t line = 0;
};
void AppendShapeRow(std::string& csv, const ShapeRow& row);
std::vector<ShapeRow> ReadShapesCsv(const std::string& path);

// ---- warnings.csv ---------------------------------------------------------------------------
struct WarningRow {
  double time = 0.0;
  std::string tracker;
  int track = -1;  ///< -1 (empty field): no estimate of the object
  std::string object;
  bool warn = false;
  double ttc = std::numeric_limits<double>::quiet_NaN();
  bool reference_warn = false;
  double reference_ttc = std::numeric_limits<double>::quiet_NaN();
  bool actual = false;  ///< column actual_collision
  double actual_ttc = std::numeric_limits<double>::quiet_NaN();
  std::size_t line = 0;
};
void AppendWarningRow(std::string& csv, const WarningRow& row);
/// Flags must be 0 or 1 (column named otherwise).
std::vector<WarningRow> ParseWarningsCsv(const std::string& text, const std::string& name);
std::vector<WarningRow> ReadWarningsCsv(const std::string& path);

// ---- grids.jsonl and ceiling.jsonl ----------------------------------------------------------
/// round(P * 255) per cell, row-major (NaN: 0.5, clamped to [0, 1]): the "p" of a grid line.
std::vector<std::uint8_t> QuantizeGrid(const std::vector<float>& probability);

/// One line of grids.jsonl (a grid-tracker track's map at one scan) or, with `object` set and
/// tracker/track unused, of ceiling.jsonl (a target's mapping-ceiling map).
struct GridRecord {
  double time = 0.0;
  std::string tracker;  ///< grids.jsonl
  int track = -1;       ///< grids.jsonl
  std::string object;   ///< ceiling.jsonl
  double cell_size = 0.0;
  int width = 0, height = 0;
  tracker::Pose2 world_T_grid;   ///< lower-left corner of cell (0, 0)
  std::vector<std::uint8_t> p;   ///< round(P * 255), row-major
  std::size_t line = 0;
};
/// One JSON line (with its '\n').
std::string GridJsonLine(const GridRecord& grid);
std::string CeilingJsonLine(const GridRecord& grid);
std::vector<GridRecord> ReadGridsJsonl(const std::string& path);
std::vector<GridRecord> ReadCeilingJsonl(const std::string& path);

// ---- objects.json ---------------------------------------------------------------------------
struct ObjectPart {
  tracker::Polygon polygon;
  double z_min = 0.0, z_max = 0.0;
};
struct ObjectRecord {
  std::string id;
  tracker::Polygon polygon;  ///< object frame, CCW
  double z_min = 0.0, z_max = 0.0;
  std::string kind;
  bool is_static = false;
  double appear = 0.0;
  double disappear = std::numeric_limits<double>::infinity();  ///< null in the file
  std::vector<ObjectPart> parts;
};
/// `objects` in file order (the simulator puts the ego first). Polygons are rounded to 6 decimals.
std::string ObjectsJson(const std::vector<ObjectRecord>& objects);
/// File order. polygon (>= 3 points) is required; height, kind, static, appear, disappear and
/// parts are optional.
std::vector<ObjectRecord> ReadObjectsJson(const std::string& path);

// ---- sensors (run.json "sensors", `track --sensors`) ----------------------------------------
nlohmann::ordered_json SensorsToJson(const std::vector<tracker::SensorInfo>& sensors);
/// Missing optional keys keep SensorInfo's defaults (only id is required). Throws
/// InputError(file, 0, "sensors[i].key: message").
std::vector<tracker::SensorInfo> SensorsFromJson(const nlohmann::json& sensors, const std::string& file);
/// A JSON file with the sensors: run.json (its "sensors"), {"sensors": [...]} or a bare array.
std::vector<tracker::SensorInfo> ReadSensorsFile(const std::string& path);

// ---- run.json -------------------------------------------------------------------------------
struct LaneRecord {
  tracker::Vec2 from = tracker::Vec2::Zero(), to = tracker::Vec2::Zero();
  double width = 3.5;
};

/// The inputs of `shapetrack track` (run.json of recorded scans).
struct RecordedInputs {
  std::string scans_file, ego_file, sensors_file;
  std::string frame;  ///< what the output frame is
};

/// run.json. `shapetrack run` writes scenario_file, perturbed and targets; `shapetrack track`
/// writes `recorded` (true) and its inputs instead. lanes and statics are written if not empty.
struct RunInfo {
  std::string scenario;
  std::string scenario_file;
  bool recorded = false;
  RecordedInputs inputs;  ///< if recorded
  std::uint64_t seed = 0;
  std::vector<std::string> trackers;
  std::string association;
  bool perturbed = false;
  double duration = 0.0;
  /// s per sweep; NaN when a read run.json has none.
  double scan_period = std::numeric_limits<double>::quiet_NaN();
  int scans = 0;
  std::vector<tracker::SensorInfo> sensors;
  std::vector<LaneRecord> lanes;
  std::vector<std::string> statics;
  std::vector<std::string> targets;
  std::string preset;
  nlohmann::ordered_json tracker_options = nlohmann::ordered_json::object();
  /// The collision predictor's settings (`collision`: horizon, step, margin; s, s, m), written
  /// when has_collision (a run with collision evaluation); false when a read file has none.
  bool has_collision = false;
  double collision_horizon = 0.0, collision_step = 0.0, collision_margin = 0.0;
};
std::string RunJson(const RunInfo& run);
/// Every key is optional (render loads partial folders); a present key must have its type.
RunInfo ReadRunJson(const std::string& path);

// ---- metrics.json ---------------------------------------------------------------------------
/// metric name -> value; NaN is written as null.
using MetricValues = std::map<std::string, double>;
nlohmann::ordered_json MetricValuesToJson(const MetricValues& metrics);
/// Inverse (null -> NaN). Throws std::invalid_argument("metrics.NAME: ...") on a non-number.
MetricValues MetricValuesFromJson(const nlohmann::json& j);

struct TrackerMetrics {
  std::string tracker;
  std::vector<std::pair<std::string, MetricValues>> objects;  ///< file order
  bool has_scene = false;
  MetricValues scene;
};
struct RunMetrics {
  std::string scenario;
  std::uint64_t seed = 0;
  std::string association;
  std::vector<TrackerMetrics> trackers;  ///< file order
};
std::string MetricsJson(const RunMetrics& metrics);
RunMetrics ReadMetricsJson(const std::string& path);

// ---- the folder -------------------------------------------------------------------------------
/// Parses a JSON text; throws InputError(name, line, "invalid JSON: ...").
nlohmann::json ParseJson(const std::string& text, const std::string& name, std::size_t line = 0);

}  // namespace shapetrack::io
