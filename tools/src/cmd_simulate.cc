// `shapetrack simulate SCENARIO --out DIR [--seed N] [--truth-rate scan|physics] [--max-output-gb G]`: runs the simulator alone and writes
// scans.csv, truth.csv, objects.json, ego.csv and scenario.yaml (docs/outputs.md).
#include <cstdint>
#include <cstdio>
#include <string>

#include "command.h"
#include "output_estimate.h"
#include "output_lock.h"
#include "scenario_args.h"
#include "shapetrack/sim/recorder.h"
#include "shapetrack/sim/scenario.h"

namespace shapetrack::tools {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
  uint64_t seed = 1;
  bool perturb = false;
  std::string truth_rate = "scan";
  double max_output_gb = kDefaultMaxOutputGb;
};

void AddSimulate(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate a scenario: synthetic LD-MRS scans with exact truth");
  cmd->add_option("scenario", args->scenario, "scenario YAML file")->required();
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--seed", args->seed, "run seed (sensor noise, dropouts, clutter, ego noise)");
  cmd->add_flag("--perturb", args->perturb, "draw the scenario's Monte-Carlo perturbations from the seed");
  AddTruthRateArg(*cmd, args->truth_rate);
  AddMaxOutputArg(*cmd, args->max_output_gb);
  cmd->callback([args, &exit_code]() {
    sim::ScenarioSpec spec = LoadScenarioArg(args->scenario);
    if (args->perturb) spec = sim::ApplyPerturbations(spec, args->seed);
    const sim::TruthRate rate = TruthRateArg(args->truth_rate);
    CheckSimulateOutput(spec, args->seed, rate, args->max_output_gb);
    const auto lock = LockOutputFolder(args->out, "simulate");
    sim::SimulateToFolder(spec, args->seed, args->out, rate);
    std::fprintf(stderr, "simulate: %s -> %s (seed %llu)\n", args->scenario.c_str(), args->out.c_str(),
                 static_cast<unsigned long long>(args->seed));
    exit_code = 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("simulate", &shapetrack::tools::AddSimulate);
