// Scenario sweeps (`shapetrack mc --sweep KEY=v1,v2,...`, docs/montecarlo.md "Sweeps"): one
// Monte-Carlo batch per point of a parameter grid (or of zipped value lists) over scenario keys.
// Each point is a batch of its own in OUT/points/pNNN/ (its scenario.yaml, mc.json, runs/,
// runs.csv, summary.json), resumable and shardable like any batch; OUT/sweep.json holds the
// sweep's identity and OUT/sweep.csv the key metrics per point. Every point uses the same batch
// seed, so run i of every point has the same noise draws (common random numbers): differences
// between points are paired.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/sim/scenario.h"

namespace shapetrack::eval {

/// One swept key and its values (YAML text each, as in sim::ScenarioOverride).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
  /// Axes with the same group >= 0 move together (their i-th values form one step); an axis with
  /// group -1 is a group of its own. A sweep file's `keys:` entry makes a group.
  int group = -1;
};

struct SweepSpec {
  std::vector<SweepAxis> axes;
  bool zip = false;  ///< true: every axis in one group (the i-th values of all together)
  /// Problems as "key: message; ..." (empty if valid): no axis, an axis without values, a key
  /// twice, axes of one group with different lengths, more than kMaxSweepPoints points.
  [[nodiscard]] std::string Validate() const;
  /// The groups in order of their first axis, each the indices of its axes. The points are
  /// every combination of the groups' steps, the last group varying fastest.
  [[nodiscard]] std::vector<std::vector<std::size_t>> Groups() const;
};

constexpr int kMaxSweepPoints = 10000;

/// One point: its index (grid order: the last axis varies fastest) and its key values.
struct SweepPoint {
  int index = 0;
  std::vector<sim::ScenarioOverride> values;
  std::string Folder() const;  ///< "points/p007"
  std::string Label() const;   ///< "objects[0].motion.start.speed=7, sensor_defaults.frequency_hz=25"
};

std::vector<SweepPoint> SweepPoints(const SweepSpec& spec);

/// "KEY=v1,v2,..." (commas inside [] or {} do not split). Throws std::invalid_argument with the
/// problem ("expected KEY=v1,v2,...").
SweepAxis ParseSweepArgument(const std::string& argument);

/// A sweep file (YAML, docs/schema/sweep.schema.json): the scenario (relative to the file), the
/// mode and the parameters; optionally the batch's runs, seed, trackers, preset and tracker
/// options (`set`), so that one command reproduces a figure.
struct SweepFile {
  std::string scenario;  ///< resolved against the sweep file's folder
  SweepSpec spec;
  std::optional<int> runs;
  std::optional<uint64_t> seed;
  std::vector<std::string> trackers;
  std::string preset;
  std::vector<std::string> sets;  ///< tracker options "key.path=value", applied before any --set
};
/// Throws io::InputError listing every located problem (FILE:LINE:COL: key: message).
SweepFile LoadSweepFile(const std::string& path);

struct SweepOptions {
  MonteCarloOptions mc;  ///< the batch of every point; mc.run.scenario_path is the base scenario,
                         ///< mc.out_dir the sweep folder
  SweepSpec spec;
};

struct SweepSummary {
  int points = 0;
  MonteCarloSummary total;  ///< summed over the points
};

/// Checks every point's scenario (io::InputError naming the point and key on a problem, before
/// anything is written), then runs the points in order, each resumed from what its folder holds.
/// Throws io::InputError if the folder holds a different sweep. `on_point` (optional) is told
/// each point before it runs.
SweepSummary RunSweep(const SweepOptions& options, RunFunction run_fn = {},
                      const std::function<void(const SweepPoint&, int count)>& on_point = {});

/// True if `dir` holds sweep.json.
bool IsSweepFolder(const std::string& dir);

/// The point folders ("points/p000", ...) that dir/sweep.json lists, in point order.
std::vector<std::string> SweepPointFolders(const std::string& dir);

/// Rewrites dir/sweep.csv from the points' summary.json files (docs/outputs.md "sweep.csv").
void WriteSweepCsv(const std::string& dir);

/// Merges shard folders of one sweep into `out_dir`: every point merged as MergeMonteCarlo does,
/// then sweep.json (shard 0/1) and sweep.csv. Throws io::InputError if they are not shards of one
/// sweep.
void MergeSweep(const std::vector<std::string>& dirs, const std::string& out_dir, bool allow_partial = false);

}  // namespace shapetrack::eval
