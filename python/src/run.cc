// shapetrack.run and shapetrack.mc: the run and Monte-Carlo folders of `shapetrack run` and
// `shapetrack mc` (docs/outputs.md), from the same eval:: and render:: calls as tools/src/cmd_run.cc
// and cmd_mc.cc, with the options of a dict instead of flags.
#include <optional>
#include <string>
#include <vector>

#include "common.h"
#include "shapetrack/eval/folder_kind.h"
#include "shapetrack/eval/folder_lock.h"
#include "shapetrack/eval/scenario_sweep.h"
#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/runner.h"
#include "shapetrack/render/report.h"
#include "shapetrack/tracker/core/validation.h"

namespace shapetrack::python {
namespace {

// "grid,kf" or ["grid", "kf"].
std::vector<std::string> TrackerList(const py::object& trackers) {
  std::vector<std::string> out;
  if (py::isinstance<py::str>(trackers)) {
    const std::string s = trackers.cast<std::string>();
    std::size_t begin = 0;
    while (begin <= s.size()) {
      const std::size_t end = std::min(s.find(',', begin), s.size());
      if (end > begin) out.push_back(s.substr(begin, end - begin));
      begin = end + 1;
    }
    return out;
  }
  return trackers.cast<std::vector<std::string>>();
}

// Every item of a Validate() text ("key.path: message; ...") as a diagnostic of `source`.
[[noreturn]] void RaiseInvalid(const std::string& source, const std::string& problems) {
  std::vector<sim::Diagnostic> diagnostics;
  for (const std::string& item : tracker::SplitOptionErrors(problems)) {
    const auto colon = item.find(": ");
    if (colon == std::string::npos)
      diagnostics.push_back(sim::Diagnostic{source, 0, 0, "", item});
    else
      diagnostics.push_back(sim::Diagnostic{source, 0, 0, item.substr(0, colon), item.substr(colon + 2)});
  }
  RaiseDiagnostics(Errors().options_error, diagnostics);
}

// The run options the `run` and `mc` flags set (tools/src/run_args.h, ApplyTrackerArgs).
eval::RunOptions MakeRunOptions(const std::string& scenario, const py::object& trackers, const std::string& association,
                                const py::object& options, const py::object& tracker_config,
                                std::optional<int> max_misses, std::optional<double> warn_horizon,
                                std::optional<double> warn_step, std::optional<double> warn_margin) {
  LoadScenarioOrRaise(scenario);  // ScenarioError with every located problem, before anything runs
  eval::RunOptions o;
  o.scenario_path = scenario;
  o.trackers = TrackerList(trackers);
  o.association = association;
  const config::TrackerConfig config =
      ResolveOptions(options, tracker_config.is_none() ? std::string() : PathArg(tracker_config));
  o.tracker_options = config.tracker;
  o.pipeline_options = config.pipeline;
  o.instance_options =
      InstanceOptions(options, tracker_config.is_none() ? std::string() : PathArg(tracker_config), o.trackers);
  o.preset = config.preset;
  if (max_misses) o.max_misses = *max_misses;
  if (warn_horizon) o.collision.horizon = *warn_horizon;
  if (warn_step) o.collision.step = *warn_step;
  if (warn_margin) o.collision.margin = *warn_margin;
  return o;
}

const char* const kRunDoc =
    "As `shapetrack run SCENARIO --out OUT`: simulates, tracks and scores in this process and writes the "
    "run folder (docs/outputs.md; report.html unless report=False). Returns OUT. trackers: list or "
    "'grid,kf'; options: dict as for options() (may hold 'preset'); tracker_config: a YAML file, applied "
    "before `options`. Raises ScenarioError, OptionsError, FolderInUse.";

// One swept value as YAML text: a str as written, a bool as true/false, a number as Python
// prints it (12.5, 25).
std::string SweepValueText(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) return py::str(py::repr(v));
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  RaiseInvalid("mc sweep", key + ": a value must be a number, a bool or a str (got " +
                               py::str(py::type::of(v).attr("__name__")).cast<std::string>() + ")");
  return "";
}

// sweep= as {KEY: [v1, v2, ...]}, [(KEY, [v1, ...]), ...] or ["KEY=v1,v2", ...].
eval::SweepSpec SweepSpecArg(const py::object& sweep, bool zip) {
  eval::SweepSpec spec;
  spec.zip = zip;
  auto axis = [&](const py::handle& key, const py::handle& values) {
    if (!py::isinstance<py::str>(key)) RaiseInvalid("mc sweep", "a key must be a str such as 'objects[0].motion.start.speed'");
    eval::SweepAxis a;
    a.key = key.cast<std::string>();
    if (py::isinstance<py::str>(values) || !py::isinstance<py::iterable>(values))
      RaiseInvalid("mc sweep", a.key + ": expected a list of values");
    for (const py::handle v : values) a.values.push_back(SweepValueText(v, a.key));
    spec.axes.push_back(a);
  };
  if (py::isinstance<py::dict>(sweep)) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(sweep)) axis(k, v);
    return spec;
  }
  if (py::isinstance<py::str>(sweep) || !py::isinstance<py::iterable>(sweep))
    RaiseInvalid("mc sweep", "expected {KEY: [values]}, [(KEY, [values]), ...] or ['KEY=v1,v2', ...]");
  for (const py::handle item : sweep) {
    if (py::isinstance<py::str>(item)) {
      try {
        spec.axes.push_back(eval::ParseSweepArgument(item.cast<std::string>()));
      } catch (const std::invalid_argument& e) {
        RaiseInvalid("mc sweep", e.what());
      }
    } else if (py::isinstance<py::tuple>(item) && py::len(item) == 2) {
      const py::tuple t = py::reinterpret_borrow<py::tuple>(item);
      axis(t[0], t[1]);
    } else {
      RaiseInvalid("mc sweep", "each item is 'KEY=v1,v2' or (KEY, [values])");
    }
  }
  return spec;
}

const char* const kMcDoc =
    "As `shapetrack mc SCENARIO --runs N --out OUT`: a Monte-Carlo batch (docs/montecarlo.md), resuming "
    "whatever OUT holds; shard=(I, N) runs the indices i with i % N == I. Writes mc.json, runs/, runs.csv, "
    "summary.json (and report.html for an unsharded batch unless report=False). Returns OUT. "
    "sweep={KEY: [v1, v2], ...} (or [(KEY, values)], or ['KEY=v1,v2']) runs one such batch per point of "
    "the grid of values (zip=True: the i-th values together) into OUT/points/pNNN, as `mc --sweep` "
    "(docs/montecarlo.md \"Sweeps\"), with OUT/sweep.json, sweep.csv and the sweep report.";

}  // namespace

void BindRun(py::module_& m) {
  m.def(
      "run",
      [](const py::object& scenario_arg, const py::object& out_arg, uint64_t seed, const py::object& trackers,
         const std::string& association, const py::object& options, const py::object& tracker_config, bool perturb,
         bool write_grids, std::optional<int> max_misses, std::optional<double> warn_horizon,
         std::optional<double> warn_step, std::optional<double> warn_margin, bool report) {
        const std::string out = PathArg(out_arg);
        eval::RunOptions o = MakeRunOptions(PathArg(scenario_arg), trackers, association, options, tracker_config,
                                            max_misses, warn_horizon, warn_step, warn_margin);
        o.seed = seed;
        o.out_dir = out;
        o.perturb = perturb;
        o.write_grids = write_grids;
        if (const std::string e = o.Validate(); !e.empty()) RaiseInvalid("run", e);
        {
          py::gil_scoped_release release;
          const eval::FolderLock lock(out, "shapetrack.run (python)");
          eval::TakeFolderKind(out, "run", "run");  // as the command: a folder of another kind is refused
          eval::RunScenario(o);
          if (report) render::WriteRunReport(out);
        }
        return out;
      },
      py::arg("scenario"), py::arg("out"), py::arg("seed") = 1,
      py::arg("trackers") = std::vector<std::string>{"grid", "kf"}, py::arg("association") = "oracle",
      py::arg("options") = py::none(), py::arg("tracker_config") = py::none(), py::arg("perturb") = false,
      py::arg("write_grids") = true, py::arg("max_misses") = py::none(), py::arg("warn_horizon") = py::none(),
      py::arg("warn_step") = py::none(), py::arg("warn_margin") = py::none(), py::arg("report") = true, kRunDoc);

  m.def(
      "mc",
      [](const py::object& scenario_arg, const py::object& out_arg, int runs, uint64_t seed, int jobs,
         std::pair<int, int> shard, const py::object& trackers, const std::string& association,
         const py::object& options, const py::object& tracker_config, std::optional<int> max_misses,
         std::optional<double> warn_horizon, std::optional<double> warn_step, std::optional<double> warn_margin,
         bool progress, bool report, const py::object& sweep, bool zip) {
        const std::string out = PathArg(out_arg);
        eval::MonteCarloOptions o;
        o.run = MakeRunOptions(PathArg(scenario_arg), trackers, association, options, tracker_config, max_misses,
                               warn_horizon, warn_step, warn_margin);
        o.seed = seed;
        o.runs = runs;
        o.jobs = jobs;
        o.shard_index = shard.first;
        o.shard_count = shard.second;
        o.out_dir = out;
        o.progress = progress;
        if (const std::string e = o.Validate(); !e.empty()) RaiseInvalid("mc", e);
        if (!sweep.is_none()) {  // a batch per point (docs/montecarlo.md "Sweeps")
          eval::SweepOptions so;
          so.mc = o;
          so.spec = SweepSpecArg(sweep, zip);
          if (const std::string e = so.spec.Validate(); !e.empty()) RaiseInvalid("mc sweep", e);
          py::gil_scoped_release release;
          const eval::FolderLock lock(out, "shapetrack.mc (python)");
          eval::TakeFolderKind(out, "sweep", "mc");
          eval::RunSweep(so);
          if (report && o.shard_count == 1) {
            for (const std::string& p : eval::SweepPointFolders(out)) render::WriteMonteCarloReport(out + "/" + p);
            render::WriteSweepReport(out);
          }
          return out;
        }
        {
          py::gil_scoped_release release;
          const eval::FolderLock lock(out, "shapetrack.mc (python)");
          eval::TakeFolderKind(out, "mc", "mc");
          eval::RunMonteCarlo(o);
          if (report && o.shard_count == 1) render::WriteMonteCarloReport(out);
        }
        return out;
      },
      py::arg("scenario"), py::arg("out"), py::arg("runs") = 10, py::arg("seed") = 1, py::arg("jobs") = 0,
      py::arg("shard") = std::pair<int, int>{0, 1}, py::arg("trackers") = std::vector<std::string>{"grid", "kf"},
      py::arg("association") = "oracle", py::arg("options") = py::none(), py::arg("tracker_config") = py::none(),
      py::arg("max_misses") = py::none(), py::arg("warn_horizon") = py::none(), py::arg("warn_step") = py::none(),
      py::arg("warn_margin") = py::none(), py::arg("progress") = false, py::arg("report") = true,
      py::arg("sweep") = py::none(), py::arg("zip") = false, kMcDoc);
}

}  // namespace shapetrack::python
