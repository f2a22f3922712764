// Command-line options shared by `run`, `mc` and `track`: tracker selection and the tracker
// parameters most often varied (the rest keep their documented defaults).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "shapetrack/eval/runner.h"
#include "shapetrack/tracker/factory.h"

namespace shapetrack::tools {

struct TrackerArgs {
  std::string trackers = "grid,kf";
  std::string association = "oracle";
  bool perturb = false;
  int particles = -1;
  double cell_size = -1.0;
  int grid_threads = -1;
  int max_misses = -1;
};

inline std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

inline void AddTrackerArgs(CLI::App& cmd, TrackerArgs& a, bool with_perturb) {
  std::string known;
  for (const std::string& n : tracker::TrackerNames()) known += (known.empty() ? "" : ", ") + n;
  cmd.add_option("--trackers", a.trackers, "comma-separated trackers (" + known + ")")
      ->capture_default_str();
  cmd.add_option("--association", a.association,
                 "oracle (truth labels, the paper's assumption) or pipeline (segmentation + GNN)")
      ->capture_default_str()
      ->check(CLI::IsMember({"oracle", "pipeline"}));
  if (with_perturb)
    cmd.add_flag("--perturb", a.perturb,
                 "apply the scenario's Monte-Carlo perturbations drawn from the seed (as mc does)");
  cmd.add_option("--particles", a.particles, "grid tracker: particles per track (default 100)");
  cmd.add_option("--cell-size", a.cell_size, "grid tracker: cell edge length in m (default 0.2)");
  cmd.add_option("--grid-threads", a.grid_threads, "grid tracker: threads per track (0 = all cores)");
  cmd.add_option("--max-misses", a.max_misses,
                 "oracle association: drop a track after this many scans without points (default 10)");
}

inline void ApplyTrackerArgs(const TrackerArgs& a, eval::RunOptions& o) {
  o.trackers = SplitList(a.trackers);
  o.association = a.association;
  o.perturb = a.perturb;
  if (a.particles >= 0) o.tracker_options.grid.num_particles = a.particles;
  if (a.cell_size >= 0) o.tracker_options.grid.cell_size = a.cell_size;
  if (a.grid_threads >= 0) o.tracker_options.grid.num_threads = a.grid_threads;
  if (a.max_misses >= 0) o.max_misses = a.max_misses;
}

/// A short human-readable table of the headline metrics on stdout.
inline void PrintMetricsTable(const eval::RunResult& r) {
  const char* cols[] = {"position_rmse", "speed_rmse", "heading_rmse", "lateral_velocity_max",
                        "anchor_drift_std", "hull_iou", "track_losses"};
  std::printf("%-8s %-14s", "tracker", "object");
  for (const char* c : cols) std::printf(" %14s", c);
  std::printf("\n");
  for (const eval::ObjectResult& o : r.objects) {
    std::printf("%-8s %-14s", o.tracker.c_str(), o.object.c_str());
    for (const char* c : cols) {
      const auto it = o.metrics.find(c);
      if (it == o.metrics.end() || !std::isfinite(it->second))
        std::printf(" %14s", "-");
      else
        std::printf(" %14.3f", it->second);
    }
    std::printf("\n");
  }
}

}  // namespace shapetrack::tools
