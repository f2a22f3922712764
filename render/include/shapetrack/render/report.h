// Self-contained HTML reports (every image embedded as a base64 PNG, no external resource):
// one per run folder (scenario summary, snapshot frames, each grid track's final map with its
// hull like the paper's Fig. 6/7, speed over time per tracker against truth like Fig. 8,
// position and heading error over time, the metrics table) and one per Monte-Carlo folder
// (distribution of each metric per tracker as box plots, the paired comparison).
//
// The page carries one small inline script that marks <body data-images="OK/N" data-errors="E">
// after load, so a headless browser test can check that every image decoded.
#pragma once

#include <string>
#include <vector>

#include "shapetrack/render/run_record.h"

namespace shapetrack::render {

struct ReportOptions {
  /// Snapshot moments per tracked object (first track, middle, leaving the FOV or occluded, last
  /// scan, in that priority: first, last, leave, middle), each as an ego view and a zoom on the
  /// object; plus one whole-scene frame. Without tracked objects: frames spread over the run.
  int snapshots = 4;
  int snapshot_width = 960;
  int snapshot_height = 540;
  int plot_width = 920;
  int plot_height = 320;
  int grid_size = 320;         ///< px, square grid-map images
  int max_grid_tracks = 12;    ///< longest-lived grid tracks shown

  /// Problems as "key.path: message; ..." (empty if valid), collected with tracker::OptionErrors
  /// (tracker/core/validation.h), like every options struct.
  [[nodiscard]] std::string Validate() const;
};

/// A moment of the run worth a snapshot for one tracked object.
struct SnapshotMoment {
  double time = 0.0;
  std::string object;
  std::vector<std::string> reasons;  ///< "first track", "middle of the track", "leaves the FOV", ...
};

/// The snapshot moments of every tracked object (objects.json order, then time). A moment is
/// only ever a scan that shows the object: one of its track records (an estimate is drawn) at
/// which it has returns in the drawn sweep and its whole true outline lies inside the report's
/// ego view of view_width x view_height px, at least 5% of view_width from its edges (failing
/// every such scan, any part of the outline in the view; failing that, returns only). Among those "shown" scans: the first ("first track", or "first track in
/// view" when the track began outside the view or without returns), the one nearest the middle
/// of the first and last, the last one before the first scan after the first track where it had
/// scan points in the previous sweep but none in this one ("leaves the FOV" if its center is
/// then outside every sensor's field of view, else "occluded"), and the last: "last scan" if
/// within 1.5 scan periods of its last truth row, else "last estimate" (the track ended before
/// the object did), "last in view" (later returns lie outside the view) or "last returns". At most `max_per_object`, in the priority first, last, leave, middle; a
/// moment closer than max(0.5 s, 2 scan periods) to a higher-priority one is merged into it (its
/// reason added), so the first and last moments always stay.
std::vector<SnapshotMoment> SnapshotMoments(const LoadedRun& record, int max_per_object, int view_width = 960,
                                            int view_height = 540);

/// The run report's HTML.
std::string RunReportHtml(const LoadedRun& record, const ReportOptions& options = {});
/// The times of the frames the run report draws (snapshot moments, or frames spread over the
/// run, and the whole scene at the end): the sweeps (t - scan_period, t] whose scan rows it needs.
std::vector<double> ReportFrameTimes(const LoadedRun& record, const ReportOptions& options = {});
/// The run folder as the report needs it (issue 28, item 9): scans.csv's object rows, which say
/// when an object has returns, and every row of the sweeps ReportFrameTimes draws; RunReportHtml
/// of it is the page of LoadRun(run_dir) at a fraction of the cost (paper-2 with the ideal
/// sensor: 16k + the drawn sweeps' rows of 456k).
LoadedRun LoadRunForReport(const std::string& run_dir, const ReportOptions& options = {});
/// Loads `run_dir` (LoadRunForReport) and writes run_dir/report.html atomically. Throws io::InputError for a
/// malformed run folder.
void WriteRunReport(const std::string& run_dir, const ReportOptions& options = {});

/// The Monte-Carlo report's HTML from mc_dir/runs.csv and mc_dir/summary.json.
std::string MonteCarloReportHtml(const std::string& mc_dir, const ReportOptions& options = {});
/// Writes mc_dir/report.html atomically.
void WriteMonteCarloReport(const std::string& mc_dir, const ReportOptions& options = {});

/// The sweep report's HTML (`mc --sweep`) from sweep_dir/sweep.json and sweep_dir/sweep.csv: per
/// key metric and object, the mean and its 95 % CI against the swept parameter, per tracker.
std::string SweepReportHtml(const std::string& sweep_dir, const ReportOptions& options = {});
/// Writes sweep_dir/report.html atomically.
void WriteSweepReport(const std::string& sweep_dir, const ReportOptions& options = {});
/// True if `dir` looks like a Monte-Carlo folder (has runs.csv or summary.json).
bool IsMonteCarloDir(const std::string& dir);

/// Escapes &, <, >, " and ' for HTML text and attributes.
std::string HtmlEscape(const std::string& text);

}  // namespace shapetrack::render
