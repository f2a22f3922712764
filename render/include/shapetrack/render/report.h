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

#include "shapetrack/render/run_record.h"

namespace shapetrack::render {

struct ReportOptions {
  int snapshots = 4;           ///< snapshot frames spread over the run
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

/// The run report's HTML.
std::string RunReportHtml(const LoadedRun& record, const ReportOptions& options = {});
/// Loads `run_dir` and writes run_dir/report.html atomically. Throws io::InputError for a
/// malformed run folder.
void WriteRunReport(const std::string& run_dir, const ReportOptions& options = {});

/// The Monte-Carlo report's HTML from mc_dir/runs.csv and mc_dir/summary.json.
std::string MonteCarloReportHtml(const std::string& mc_dir, const ReportOptions& options = {});
/// Writes mc_dir/report.html atomically.
void WriteMonteCarloReport(const std::string& mc_dir, const ReportOptions& options = {});

/// True if `dir` looks like a Monte-Carlo folder (has runs.csv or summary.json).
bool IsMonteCarloDir(const std::string& dir);

/// Escapes &, <, >, " and ' for HTML text and attributes.
std::string HtmlEscape(const std::string& text);

}  // namespace shapetrack::render
