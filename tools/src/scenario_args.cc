#include "scenario_args.h"

#include <cstdio>

#include "command.h"

namespace shapetrack::tools {

sim::ScenarioSpec LoadScenarioArg(const std::string& path) {
  const sim::LoadResult loaded = sim::LoadScenarioFile(path);
  for (const auto& w : loaded.warnings) std::fprintf(stderr, "warning: %s\n", w.ToString().c_str());
  if (!loaded.scenario) {
    std::string msg;
    for (const auto& e : loaded.errors) msg += (msg.empty() ? "" : "\n") + e.ToString();
    throw BadInput(msg);
  }
  return *loaded.scenario;
}

void AddViewArgs(CLI::App& cmd, ViewArgs& args, const std::string& follow_default, const std::string& seed_help,
                 const std::string& beams_help) {
  args.follow = follow_default;
  cmd.add_option("--size", args.size, "image size WxH (video: even numbers)")->capture_default_str();
  cmd.add_option("--follow", args.follow, "camera: ego, fixed (whole scene) or an object id")
      ->capture_default_str();
  cmd.add_option("--seed", args.seed, seed_help)->capture_default_str();
  cmd.add_flag("--beams", args.beams, beams_help);
}

}  // namespace shapetrack::tools
