#include "output_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "command.h"
#include "shapetrack/sim/output_estimate.h"
#include "shapetrack/tracker/assembly/factory.h"
#include "shapetrack/tracker/common/random.h"

namespace shapetrack::tools {
namespace {

// Bytes per row or record, measured on the shipped scenarios' outputs (docs/reliability.md,
// "Output volume"): they vary with the number of digits, not with the scenario's size.
constexpr double kTrackRow = 110;        // tracks.csv, one per estimate
constexpr double kShapeRows = 8 * 34;    // shapes.csv, a hull of ~8 vertices per estimate
constexpr double kGridOverhead = 220;    // grids.jsonl line without its cells
constexpr double kWarningRow = 42;       // warnings.csv, per scan, tracker and target
constexpr double kCeilingLine = 1200;    // ceiling.jsonl, per grid tracker and target
constexpr double kMetricsEntry = 3300;   // metrics.json, per tracker and (target or scene)
constexpr double kRunJson = 6000;
constexpr double kRunReportBase = 400e3;       // report.html of a run: snapshots, tables
constexpr double kRunReportPerTarget = 150e3;  // and three plots per target
constexpr double kMcRunEntry = 1400;     // runs/run-N.json, per tracker and (target or scene)
constexpr double kMcCsvRow = 550;        // runs.csv, the same rows
constexpr double kMcSummaryEntry = 18e3; // summary.json, per tracker and (target or scene)
constexpr double kMcJson = 5e3;
constexpr double kMcReportBase = 0.1e6;        // report.html of a batch: the summary tables
constexpr double kMcReportPerTracker = 0.35e6; // and the distribution plots (zlib PNGs) in the groups
constexpr double kSweepCsvEntry = 4000;        // sweep.csv, per point, tracker (and pair) and target
constexpr double kSweepReport = 1.5e6;         // the sweep's report.html

std::string Bytes(double b) {
  char buf[64];
  if (b >= 1e9)
    std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  else if (b >= 1e6)
    std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
  return buf;
}

void AddSim(OutputEstimate& e, const sim::SimulationOutputEstimate& s) {
  e.files.push_back({"scans.csv", s.scans_csv});
  e.files.push_back({"truth.csv", s.truth_csv});
  e.files.push_back({"ego.csv", s.ego_csv});
  e.files.push_back({"objects.json", s.objects_json});
  e.files.push_back({"visibility.csv", s.visibility_csv});
  e.files.push_back({"scenario.yaml", s.scenario_yaml});
}

// Mean cells of a target's grid: its outline's bounding box in cells.
double MeanGridCells(const sim::ScenarioSpec& spec, double cell) {
  double sum = 0;
  int n = 0;
  for (const sim::ObjectSpec& o : spec.objects) {
    if (o.is_static) continue;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const sim::ShapePart& p : o.shape.parts)
      for (const auto& v : p.polygon) {
        x0 = std::min(x0, v.x()), x1 = std::max(x1, v.x());
        y0 = std::min(y0, v.y()), y1 = std::max(y1, v.y());
      }
    if (x1 < x0) continue;
    sum += std::ceil((x1 - x0) / cell + 1) * std::ceil((y1 - y0) / cell + 1);
    ++n;
  }
  return n ? sum / n : 0.0;
}

bool Loads(const std::string& path, sim::ScenarioSpec* spec) {
  const sim::LoadResult r = sim::LoadScenarioFile(path);
  if (!r.scenario) return false;
  *spec = *r.scenario;
  return true;
}

}  // namespace

void AddTruthRateArg(CLI::App& cmd, std::string& rate) {
  cmd.add_option("--truth-rate", rate,
                 "rows of truth.csv: at the scan times (scan) or at every physics step (physics, "
                 "~scan_period/physics_dt times larger)")
      ->capture_default_str()
      ->check(CLI::IsMember({"scan", "physics"}));
}

sim::TruthRate TruthRateArg(const std::string& rate) {
  const auto r = sim::ParseTruthRate(rate);
  if (!r) throw BadInput("--truth-rate '" + rate + "': expected scan or physics");
  return *r;
}

void AddMaxOutputArg(CLI::App& cmd, double& max_gb) {
  cmd.add_option("--max-output-gb", max_gb,
                 "refuse to start if the estimated output is larger than this many GB (0 = no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

double OutputEstimate::Total() const {
  double t = 0;
  for (const auto& [name, bytes] : files) t += bytes;
  return t;
}

std::string OutputEstimate::Describe() const {
  std::vector<std::pair<std::string, double>> largest = files;
  std::stable_sort(largest.begin(), largest.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string s = Bytes(Total()) + " (";
  for (std::size_t i = 0; i < largest.size() && i < 3; ++i)
    s += (i ? ", " : "") + largest[i].first + " " + Bytes(largest[i].second);
  return s + (largest.size() > 3 ? ", ...)" : ")");
}

OutputEstimate EstimateSimulate(const sim::ScenarioSpec& spec, uint64_t seed, sim::TruthRate rate) {
  OutputEstimate e;
  AddSim(e, sim::EstimateSimulationOutput(spec, seed, rate));
  return e;
}

OutputEstimate EstimateRun(const sim::ScenarioSpec& spec, const eval::RunOptions& o) {
  const sim::SimulationOutputEstimate s =
      sim::EstimateSimulationOutput(spec, tracker::DeriveSeed(o.seed, "sim"), o.truth_rate);
  OutputEstimate e;
  AddSim(e, s);
  const double trackers = static_cast<double>(o.trackers.size());
  // Trackers with a map write grids.jsonl rows.
  const double grid_trackers = static_cast<double>(std::count_if(o.trackers.begin(), o.trackers.end(), [](const std::string& t) {
    return tracker::ShapeModelOf(t) == tracker::ShapeModel::kFreeForm;
  }));
  const double estimates = s.seen_targets_per_scan * s.frames;  // per tracker
  const double targets = s.targets;
  e.files.push_back({"tracks.csv", estimates * trackers * kTrackRow});
  e.files.push_back({"shapes.csv", estimates * trackers * kShapeRows});
  if (o.write_grids && grid_trackers > 0) {
    const double cells = MeanGridCells(spec, o.tracker_options.grid.cell_size);
    e.files.push_back({"grids.jsonl", estimates * grid_trackers * (kGridOverhead + 2 * cells)});
    e.files.push_back({"ceiling.jsonl", grid_trackers * targets * (kCeilingLine + 2 * cells)});
  }
  if (o.collision.enabled) e.files.push_back({"warnings.csv", s.frames * trackers * targets * kWarningRow});
  e.files.push_back({"metrics.json", trackers * (targets + 1) * kMetricsEntry});
  e.files.push_back({"run.json", kRunJson});
  e.files.push_back({"report.html", kRunReportBase + targets * kRunReportPerTarget});
  return e;
}

OutputEstimate EstimateMc(const sim::ScenarioSpec& spec, const eval::MonteCarloOptions& o) {
  int targets = 0;
  for (const sim::ObjectSpec& obj : spec.objects)
    if (!obj.is_static) ++targets;
  const double entries = static_cast<double>(o.run.trackers.size()) * (targets + 1);
  // Runs of this shard: the i in [0, runs) with i % shard_count == shard_index.
  const double runs = o.runs > o.shard_index
                          ? static_cast<double>((o.runs - o.shard_index + o.shard_count - 1) / o.shard_count)
                          : 0.0;
  OutputEstimate e;
  e.files.push_back({"runs/", runs * (200 + entries * kMcRunEntry)});
  e.files.push_back({"runs.csv", runs * entries * kMcCsvRow});
  e.files.push_back({"summary.json", entries * kMcSummaryEntry});
  e.files.push_back({"mc.json", kMcJson});
  if (o.shard_count == 1)
    e.files.push_back({"report.html", kMcReportBase + kMcReportPerTracker * static_cast<double>(o.run.trackers.size())});
  return e;
}

void RefuseAboveLimit(const std::string& command, const OutputEstimate& estimate, double max_gb) {
  if (!(max_gb > 0.0)) return;
  const double total = estimate.Total();
  if (total <= max_gb * 1e9) return;
  char limit[64], raise[64];
  std::snprintf(limit, sizeof limit, "%g", max_gb);
  std::snprintf(raise, sizeof raise, "%g", std::ceil(total / 1e9 * 1.2 * 10) / 10);
  throw BadInput(command + ": the output is estimated at " + estimate.Describe() + ", " +
                 std::to_string(static_cast<long long>(total)) + " bytes, above the limit of " + limit +
                 " GB (--max-output-gb); nothing was written. If the disk has room, raise the limit, e.g. "
                 "--max-output-gb " + raise + " (0 = no limit)" +
                 (command == "simulate" || command == "run" ? ", or shorten the scenario" : ""));
}

void CheckSimulateOutput(const sim::ScenarioSpec& spec, uint64_t seed, sim::TruthRate rate, double max_gb) {
  if (!(max_gb > 0.0)) return;
  RefuseAboveLimit("simulate", EstimateSimulate(spec, seed, rate), max_gb);
}

void CheckRunOutput(const eval::RunOptions& options, double max_gb) {
  sim::ScenarioSpec spec;
  if (!(max_gb > 0.0) || !Loads(options.scenario_path, &spec)) return;
  RefuseAboveLimit("run", EstimateRun(spec, options), max_gb);
}

void CheckMcOutput(const eval::MonteCarloOptions& options, double max_gb) {
  sim::ScenarioSpec spec;
  if (!(max_gb > 0.0) || !Loads(options.run.scenario_path, &spec)) return;
  RefuseAboveLimit("mc", EstimateMc(spec, options), max_gb);
}

OutputEstimate EstimateSweep(const sim::ScenarioSpec& spec, const eval::MonteCarloOptions& options, int points) {
  // Every point is a batch of the base scenario's size (a swept value rarely changes it much).
  const OutputEstimate one = EstimateMc(spec, options);
  int targets = 0;
  for (const sim::ObjectSpec& obj : spec.objects)
    if (!obj.is_static) ++targets;
  const double n = static_cast<double>(options.run.trackers.size());
  OutputEstimate e;
  e.files.push_back({"points/", one.Total() * points});
  e.files.push_back({"sweep.csv", points * (n + n * (n - 1) / 2) * (targets + 1) * kSweepCsvEntry});
  e.files.push_back({"sweep.json", 2e3 + points * 300.0});
  if (options.shard_count == 1) e.files.push_back({"report.html", kSweepReport});
  return e;
}

void CheckSweepOutput(const eval::MonteCarloOptions& options, int points, double max_gb) {
  sim::ScenarioSpec spec;
  if (!(max_gb > 0.0) || !Loads(options.run.scenario_path, &spec)) return;
  RefuseAboveLimit("mc", EstimateSweep(spec, options, points), max_gb);
}

}  // namespace shapetrack::tools
