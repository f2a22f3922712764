// A recorded run folder (docs/outputs.md), loaded for rendering: everything render/ draws comes
// from here, never from a live simulation, so any saved run can be re-rendered. The files are
// read with io/run_folder.h (the format's one owner); this joins them (hulls to their tracks,
// points to the world frame) and answers the questions of a frame.
//
// Required: truth.csv, objects.json. Optional (drawn when present): scans.csv, ego.csv,
// run.json, tracks.csv, shapes.csv, grids.jsonl, metrics.json, warnings.csv. Malformed files throw
// io::InputError with FILE:LINE (and the key path for JSON).
//
// A recording (the folder of `shapetrack track`, run.json "recorded": true) has no truth: the
// ego's pose is dead-reckoned from its ego motion (DIR/ego.csv, else the ego_file run.json names)
// exactly as `track` placed its estimates, and the scans are DIR/scans.csv, else run.json's
// scans_file (docs/outputs.md, "Recordings").
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shapetrack/io/run_folder.h"
#include "shapetrack/io/score_input.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::render {

using tracker::Pose2;
using tracker::Vec2;

/// objects.json entry; `kind` "ego" for the ego when the file names none.
using ObjectRecord = io::ObjectRecord;

struct TruthRecord {
  double time = 0.0;
  Pose2 world_T_object;
  Vec2 velocity = Vec2::Zero();  ///< world frame, m/s
  double yaw_rate = 0.0;
  Vec2 cog = Vec2::Zero();       ///< world frame
};

struct PointRecord {
  double time = 0.0;
  int sensor = 0;
  int layer = 0;
  double azimuth = 0.0, range = 0.0;
  Vec2 p_vehicle = Vec2::Zero();  ///< at the point's time
  Vec2 p_world = Vec2::Zero();    ///< p_vehicle through the ego's truth pose at that time
  std::string label;
  int echo = 0;                   ///< 0 first echo of its beam, 1 second, 2 third (scans.csv)
  std::size_t line = 0;           ///< in scans.csv: equal times keep the file's order
};

/// Which rows of scans.csv LoadRun keeps (issue 28, item 9).
enum class ScanRows {
  kAll,      ///< every row (video, preview)
  /// Only rows labelled with an object (not ground, clutter or unlabelled): what tells which
  /// objects have returns when; LoadScanSpans adds every row of the sweeps a caller draws. The
  /// report: paper-2 with the ideal sensor keeps 16k of 456k rows.
  kObjects,
};

using EgoRecord = io::EgoRow;
using LaneRecord = io::LaneRecord;

/// One row of tracks.csv (world frame) with its hull from shapes.csv.
struct TrackRecord {
  double time = 0.0;
  std::string tracker;
  int track = -1;
  std::string object;  ///< matched truth id, empty if none
  Vec2 reference = Vec2::Zero();
  double yaw = 0.0, speed = 0.0, yaw_rate = 0.0;
  Vec2 velocity = Vec2::Zero();
  Vec2 anchor = Vec2::Zero();
  tracker::Polygon hull;  ///< world frame; empty if shapes.csv has none
};

/// One line of grids.jsonl.
using GridRecord = io::GridRecord;

/// One row of warnings.csv (the collision warnings of a (tracker, object) pair at one sweep).
using WarningRecord = io::WarningRow;

struct LoadedRun {
  std::string dir;
  std::string scenario;  ///< name (run.json, else the folder name)
  std::uint64_t seed = 0;
  double scan_period = 0.08;
  std::string association;
  std::vector<std::string> trackers;  ///< run.json order, else first appearance in tracks.csv
  std::vector<tracker::SensorInfo> sensors;
  std::vector<LaneRecord> lanes;
  std::map<std::string, ObjectRecord> objects;
  std::map<std::string, std::vector<TruthRecord>> truth;  ///< per object, sorted by time
  std::vector<PointRecord> points;                          ///< sorted by time, then file line
  /// Rows of scans.csv, whether kept in `points` or not (ScanRows::kObjects).
  std::size_t scan_rows = 0;
  std::string scans_path;  ///< the scans.csv read (empty: none)
  std::vector<EgoRecord> ego;
  std::vector<TrackRecord> tracks;                          ///< sorted by time (stable)
  std::vector<GridRecord> grids;                            ///< sorted by time (stable)
  std::vector<WarningRecord> warnings;                      ///< sorted by time (stable)
  std::optional<io::RunInfo> run;          ///< run.json, if present
  std::optional<io::RunMetrics> metrics;   ///< metrics.json, if present
  /// metrics.json's "paired" (`shapetrack score`: a scored tracker minus each other one).
  std::vector<io::PairedMetrics> paired;
  /// A recording without truth: truth holds only the ego's dead-reckoned odometry pose, objects
  /// only the ego (a nominal outline), and nothing is scored.
  bool recorded = false;
  std::string scans_from, ego_from;        ///< recording: the files the scans and the ego came from

  double StartTime() const;
  double EndTime() const;
  /// Truth of `object` linearly interpolated at `t` (yaw on the circle); nullopt outside its
  /// recorded interval (objects appear/disappear) or if unknown.
  std::optional<TruthRecord> TruthAt(const std::string& object, double t) const;
  /// Points with time in (t0, t1].
  std::vector<const PointRecord*> PointsIn(double t0, double t1) const;
  /// The latest record of every (tracker, track) with time in (t - max_age, t].
  std::vector<const TrackRecord*> TracksAt(double t, double max_age) const;
  /// The latest grid of every (tracker, track) with time in (t - max_age, t].
  std::vector<const GridRecord*> GridsAt(double t, double max_age) const;
  /// The latest warnings.csv row of every (tracker, object) with time in (t - max_age, t].
  std::vector<const WarningRecord*> WarningsAt(double t, double max_age) const;
  /// The last grid of each (tracker, track) over the whole run.
  std::vector<const GridRecord*> FinalGrids() const;
};

/// Loads a run folder. Throws io::InputError for missing/malformed files (with kObjects: in the
/// rows it parses; every row's time is read).
LoadedRun LoadRun(const std::string& dir, ScanRows scans = ScanRows::kAll);

/// Adds to `record.points` the rows of its scans.csv with a time in any of the (t0, t1] `spans`
/// that are not there yet (those LoadRun left out with ScanRows::kObjects), in the world frame,
/// keeping `points` in the order a full load has: then PointsIn of a span returns what it would
/// after LoadRun(kAll).
void LoadScanSpans(LoadedRun& record, const std::vector<std::pair<double, double>>& spans);

}  // namespace shapetrack::render
