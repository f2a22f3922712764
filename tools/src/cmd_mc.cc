// `shapetrack mc SCENARIO --runs N [--jobs J] [--seed S] [--shard I/N] --out DIR`: a Monte-Carlo
// batch (docs/montecarlo.md). Resumes whatever DIR already holds; a failed run is recorded with
// its error and does not stop the batch. With `--sweep KEY=v1,v2,...` (repeatable, `--zip`) or
// `--sweep-file F.yaml`: one such batch per point of the sweep (docs/montecarlo.md "Sweeps").
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.h"
#include "output_estimate.h"
#include "output_lock.h"
#include "run_args.h"
#include "shapetrack/eval/compare.h"
#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/scenario_sweep.h"
#include "shapetrack/render/report.h"

namespace shapetrack::tools {
namespace {

struct McArgs {
  std::string scenario;
  std::string out;
  uint64_t seed = 1;
  int runs = 10;
  int jobs = 0;
  std::string shard = "0/1";
  bool quiet = false;
  double max_output_gb = kDefaultMaxOutputGb;
  TrackerArgs trackers;
  std::vector<std::string> sweeps;  ///< --sweep KEY=v1,v2,... in order
  bool zip = false;
  std::string sweep_file;
};

// The sweep of --sweep/--zip or --sweep-file; the file's scenario, runs, seed, trackers and
// preset apply where the command line does not give them.
eval::SweepSpec SweepOfArgs(McArgs& a, const CLI::App& cmd) {
  eval::SweepSpec spec;
  if (!a.sweep_file.empty()) {
    if (!a.sweeps.empty()) throw BadInput("mc: give --sweep or --sweep-file, not both");
    const eval::SweepFile f = eval::LoadSweepFile(a.sweep_file);
    if (!a.scenario.empty() && a.scenario != f.scenario)
      throw BadInput("mc: --sweep-file " + a.sweep_file + " names its scenario (" + f.scenario +
                     "); give no SCENARIO argument");
    a.scenario = f.scenario;
    if (f.runs && cmd.get_option("--runs")->count() == 0) a.runs = *f.runs;
    if (f.seed && cmd.get_option("--seed")->count() == 0) a.seed = *f.seed;
    if (!f.trackers.empty() && cmd.get_option("--trackers")->count() == 0) {
      a.trackers.trackers.clear();
      for (const std::string& t : f.trackers) a.trackers.trackers += (a.trackers.trackers.empty() ? "" : ",") + t;
    }
    if (!f.preset.empty() && cmd.get_option("--preset")->count() == 0) a.trackers.preset = f.preset;
    a.trackers.sets.insert(a.trackers.sets.begin(), f.sets.begin(), f.sets.end());  // the command line's last
    spec = f.spec;
    if (a.zip) spec.zip = true;
  } else {
    for (const std::string& s : a.sweeps) {
      try {
        spec.axes.push_back(eval::ParseSweepArgument(s));
      } catch (const std::invalid_argument& e) {
        throw BadInput(std::string("mc: --sweep ") + e.what());
      }
    }
    spec.zip = a.zip;
  }
  RequireValid("mc --sweep", spec.Validate());
  return spec;
}

void ParseShard(const std::string& s, int& index, int& count) {
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    index = std::stoi(s.substr(0, slash), &a);
    count = std::stoi(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw BadInput("mc: --shard '" + s + "': expected I/N, e.g. 3/10 (0 <= I < N)");
  }
  if (count < 1 || index < 0 || index >= count)
    throw BadInput("mc: --shard '" + s + "': need 0 <= I < N");
}

// The sweep: a batch per point into OUT/points/pNNN, then sweep.csv and the sweep report.
void RunSweepCommand(const eval::MonteCarloOptions& o, const eval::SweepSpec& spec, bool quiet, double max_output_gb) {
  eval::SweepOptions so;
  so.mc = o;
  so.spec = spec;
  CheckSweepOutput(o, static_cast<int>(eval::SweepPoints(spec).size()), max_output_gb);
  const auto lock = LockOutputFolder(o.out_dir, "mc", "sweep");
  const eval::SweepSummary s = eval::RunSweep(so, ScopedRunFunction(), [quiet](const eval::SweepPoint& p, int n) {
    if (!quiet) std::fprintf(stderr, "mc: sweep point %d/%d: %s\n", p.index + 1, n, p.Label().c_str());
  });
  if (o.shard_count == 1) {
    for (const eval::SweepPoint& p : eval::SweepPoints(spec)) render::WriteMonteCarloReport(o.out_dir + "/" + p.Folder());
    render::WriteSweepReport(o.out_dir);
  }
  std::fprintf(stderr, "mc: sweep of %d points, shard %d/%d: %d runs (%d resumed, %d run now, %d failed) in %.1f s -> %s\n",
               s.points, o.shard_index, o.shard_count, s.total.planned, s.total.skipped, s.total.ran, s.total.failed,
               s.total.wall_seconds, o.out_dir.c_str());
}

void AddMc(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<McArgs>();
  CLI::App* cmd = app.add_subcommand("mc", "Monte-Carlo batch of one scenario: runs.csv and summary.json");
  cmd->add_option("scenario", args->scenario, "scenario YAML file (not with --sweep-file, which names its own)");
  cmd->add_option("--out", args->out, "output folder (an existing batch there is resumed)")->required();
  cmd->add_option("--runs", args->runs, "number of runs N of the whole batch")->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--seed", args->seed, "batch seed S; run i uses DeriveSeed(S, \"mc-run\", i)")
      ->capture_default_str();
  cmd->add_option("--shard", args->shard, "run only the indices i with i % N == I (format I/N)")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "no progress output");
  cmd->add_option("--sweep", args->sweeps,
                  "KEY=v1,v2,...: one batch per value of the scenario key KEY, as validate prints it "
                  "(objects[0].motion.start.speed, objects[ID].*, sensors[*].*); repeatable: every "
                  "combination, or with --zip the i-th values together")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--zip", args->zip, "sweep the --sweep value lists together (same lengths) instead of as a grid");
  cmd->add_option("--sweep-file", args->sweep_file,
                  "a sweep file (YAML: scenario, mode, parameters, runs, seed, trackers, preset, set; "
                  "docs/montecarlo.md \"Sweeps\")");
  AddMaxOutputArg(*cmd, args->max_output_gb);
  AddTrackerArgs(*cmd, args->trackers, /*with_perturb=*/false);
  cmd->callback([args, cmd, &exit_code]() {
    const bool sweep = !args->sweeps.empty() || !args->sweep_file.empty();
    if (args->zip && !sweep) throw BadInput("mc: --zip needs --sweep");
    eval::SweepSpec spec;
    if (sweep) spec = SweepOfArgs(*args, *cmd);
    if (args->scenario.empty()) throw BadInput("mc: a SCENARIO file is required (or --sweep-file)");
    eval::MonteCarloOptions o;
    ApplyTrackerArgs(args->trackers, o.run);
    o.run.scenario_path = args->scenario;
    o.seed = args->seed;
    o.runs = args->runs;
    o.jobs = args->jobs;
    o.out_dir = args->out;
    o.progress = !args->quiet;
    ParseShard(args->shard, o.shard_index, o.shard_count);
    RequireValid("mc", o.Validate());
    if (sweep) {
      RunSweepCommand(o, spec, args->quiet, args->max_output_gb);
      exit_code = 0;
      return;
    }
    CheckMcOutput(o, args->max_output_gb);
    const auto lock = LockOutputFolder(args->out, "mc", "mc");
    const eval::MonteCarloSummary s = eval::RunMonteCarlo(o, ScopedRunFunction());  // a process tracker per run
    if (o.shard_count == 1) render::WriteMonteCarloReport(args->out);
    if (!args->quiet) {  // the key metrics with their CIs over runs (summary.json "objects")
      eval::BatchInfo info;
      info.trackers = o.run.trackers;
      const std::string table = eval::KeyMetricsTable(info, eval::ReadMcRunFiles(args->out));
      std::fprintf(stderr, "mc: key metrics per tracker and object, mean and 95%% CI over runs:\n%s", table.c_str());
    }
    std::fprintf(stderr, "mc: shard %d/%d: %d runs (%d resumed, %d run now, %d failed) in %.1f s -> %s\n",
                 o.shard_index, o.shard_count, s.planned, s.skipped, s.ran, s.failed, s.wall_seconds,
                 args->out.c_str());
    exit_code = 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("mc", &shapetrack::tools::AddMc);
