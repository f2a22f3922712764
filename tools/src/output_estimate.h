// The output-volume flags of `simulate`, `run` and `mc` (--truth-rate, --max-output-gb) and the
// estimate of the bytes a command will write, checked against the limit before anything is
// written (docs/reliability.md, "Output volume"; docs/outputs.md, truth.csv).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/runner.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::tools {

/// The default of --max-output-gb.
inline constexpr double kDefaultMaxOutputGb = 20.0;

/// --truth-rate scan|physics (truth.csv's rows: at the scan times, or every physics step).
void AddTruthRateArg(CLI::App& cmd, std::string& rate);
sim::TruthRate TruthRateArg(const std::string& rate);
/// --max-output-gb G (0 = no limit).
void AddMaxOutputArg(CLI::App& cmd, double& max_gb);

/// Estimated bytes per output file, in writing order.
struct OutputEstimate {
  std::vector<std::pair<std::string, double>> files;
  double Total() const;
  /// "31.2 GB (scans.csv 30.1 GB, truth.csv 1.1 GB, ...)": the total and the largest files.
  std::string Describe() const;
};

/// What `simulate` writes.
OutputEstimate EstimateSimulate(const sim::ScenarioSpec& spec, uint64_t seed, sim::TruthRate rate);
/// What `run` writes with `options` (loads options.scenario_path; perturbations are ignored, they
/// hardly change the size). Rows of tracks/shapes/grids count the targets seen in the probe scans.
OutputEstimate EstimateRun(const sim::ScenarioSpec& spec, const eval::RunOptions& options);
/// What `mc` writes for its shard: per-run files, runs.csv, summary.json, mc.json, report.html.
OutputEstimate EstimateMc(const sim::ScenarioSpec& spec, const eval::MonteCarloOptions& options);

/// Throws BadInput (exit 2) if `estimate` is above `max_gb` (> 0): the message gives the
/// estimate, the limit and the flag that raises it.
void RefuseAboveLimit(const std::string& command, const OutputEstimate& estimate, double max_gb);

/// The checks of each command, before the output folder is locked (created): refuse above the
/// limit. run and mc load the scenario themselves; if it does not load, nothing is refused here
/// (the command then reports the scenario's errors as before).
void CheckSimulateOutput(const sim::ScenarioSpec& spec, uint64_t seed, sim::TruthRate rate, double max_gb);
void CheckRunOutput(const eval::RunOptions& options, double max_gb);
void CheckMcOutput(const eval::MonteCarloOptions& options, double max_gb);
/// A sweep of `points` batches like `options`' (mc --sweep): every point's batch, sweep.csv,
/// sweep.json and the sweep report.
OutputEstimate EstimateSweep(const sim::ScenarioSpec& spec, const eval::MonteCarloOptions& options, int points);
void CheckSweepOutput(const eval::MonteCarloOptions& options, int points, double max_gb);

}  // namespace shapetrack::tools
