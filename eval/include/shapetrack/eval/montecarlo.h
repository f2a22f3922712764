// Monte-Carlo batches of one scenario: N runs with seeds derived from (S, run index), on J
// worker threads, persisted run by run so a killed batch resumes, sharded for clusters and
// merged back to exactly the unsharded result (docs/montecarlo.md).
//
// Folder (docs/outputs.md): mc.json (the batch's identity), runs/run-NNNNNN.json (one per
// finished run, written atomically by the worker that ran it), runs.csv and summary.json
// (rewritten from every persisted run at the end, in run order, so the bytes do not depend on
// J, on the shard split or on how often the batch was resumed).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shapetrack/eval/metrics.h"
#include "shapetrack/eval/runner.h"

namespace shapetrack::eval {

/// Seed of Monte-Carlo run `index` of a batch with seed `batch_seed`:
/// DeriveSeed(batch_seed, "mc-run", index). `shapetrack run --seed <it> --perturb` re-runs it.
uint64_t MonteCarloRunSeed(uint64_t batch_seed, int index);

/// The outcome of one run as persisted in runs/run-NNNNNN.json.
struct RunRecord {
  int run = 0;
  uint64_t seed = 0;
  std::string status = "ok";  ///< "ok" or "error"
  std::string error;          ///< what() of the exception of a failed run
  /// tracker -> object -> metrics; scene-level metrics under the object "_scene".
  std::map<std::string, std::map<std::string, MetricMap>> metrics;
};

std::string RunRecordJson(const RunRecord& record);
/// Throws tracker::InputError(path, 0, ...) for malformed files.
RunRecord ParseRunRecord(const std::string& text, const std::string& path);
/// The record of a finished run (timing metrics dropped: they are not reproducible).
RunRecord MakeRunRecord(int run, uint64_t seed, const RunResult& result);

/// The identity of a batch (mc.json). Shards of one batch differ only in `shard_index`.
struct BatchInfo {
  std::string scenario;       ///< scenario name
  std::string scenario_file;
  uint64_t seed = 1;
  int runs = 0;               ///< total runs of the batch (all shards)
  std::vector<std::string> trackers;
  std::string association;
  int shard_index = 0;
  int shard_count = 1;
  /// True if `other` describes the same batch (everything but the shard and file path).
  bool SameBatch(const BatchInfo& other) const;
};
std::string BatchInfoJson(const BatchInfo& info);
BatchInfo ParseBatchInfo(const std::string& text, const std::string& path);

/// runs.csv: run,seed,tracker,object,status,error,<metrics...>; one row per run x tracker x
/// object (a failed run: one row per tracker with an empty object). Metric columns: the union
/// of all metric names, sorted. Records must be sorted by run.
std::string RunsCsv(const std::vector<RunRecord>& records);
/// summary.json: stats per tracker and metric over all (run, object) rows of successful runs,
/// per object too ("objects"), and paired differences "<a>-<b>" over the same (run, object).
std::string SummaryJson(const BatchInfo& info, const std::vector<RunRecord>& records);

/// Reads every DIR/runs/run-*.json (sorted by run). Throws tracker::InputError on bad files.
std::vector<RunRecord> ReadRunRecords(const std::string& dir);
/// Writes runs.csv and summary.json into `dir` from `records` (sorted by run).
void WriteBatchOutputs(const std::string& dir, const BatchInfo& info,
                       const std::vector<RunRecord>& records);

struct MonteCarloOptions {
  RunOptions run;        ///< scenario_path, trackers, association, tracker options; seed unused
  uint64_t seed = 1;     ///< batch seed S
  int runs = 10;         ///< N
  int jobs = 0;          ///< worker threads; 0 = all cores
  int shard_index = 0;   ///< this process runs the indices i with i % shard_count == shard_index
  int shard_count = 1;
  std::string out_dir;
  bool progress = true;  ///< progress on stderr (bar with ETA on a terminal, lines otherwise)
  void Validate() const;
};

struct MonteCarloSummary {
  int planned = 0;   ///< runs of this shard
  int skipped = 0;   ///< already persisted (resumed)
  int ran = 0;
  int failed = 0;    ///< of all persisted runs of this shard
  double wall_seconds = 0.0;
};

/// Runs the batch (resuming whatever is persisted in out_dir) and writes runs.csv and
/// summary.json. Throws tracker::InputError if out_dir holds a different batch.
/// `run_fn` replaces RunScenarioSpec (tests inject failures); default when empty.
using RunFunction = std::function<RunResult(const sim::ScenarioSpec&, const RunOptions&, int run)>;
MonteCarloSummary RunMonteCarlo(const MonteCarloOptions& options, RunFunction run_fn = {});

/// Merges shard folders into `out_dir` (runs/ copied, mc.json with shard 0/1, runs.csv,
/// summary.json). Throws tracker::InputError if the folders are not shards of one batch, two
/// folders disagree on a run, or (unless allow_partial) runs are missing.
void MergeMonteCarlo(const std::vector<std::string>& dirs, const std::string& out_dir,
                     bool allow_partial = false);

}  // namespace shapetrack::eval
