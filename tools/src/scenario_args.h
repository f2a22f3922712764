// Helpers shared by the commands that take a SCENARIO argument and draw it (simulate, preview,
// video): loading the scenario with its diagnostics, and the view options of the render commands.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "shapetrack/sim/scenario.h"

namespace shapetrack::tools {

/// Loads and validates SCENARIO: every warning goes to stderr as "warning: FILE:LINE:COL: ...";
/// if there is any error, throws BadInput listing every located error (one a line, exit 2).
sim::ScenarioSpec LoadScenarioArg(const std::string& path);

/// The view options `preview` and `video` share.
struct ViewArgs {
  std::string size = "1280x720";
  std::string follow;  ///< set by AddViewArgs to the command's default camera
  uint64_t seed = 1;
  bool beams = false;
};

/// Adds --size, --follow (default `follow_default`), --seed (described by `seed_help`) and
/// --beams (described by `beams_help`) to `cmd`.
void AddViewArgs(CLI::App& cmd, ViewArgs& args, const std::string& follow_default, const std::string& seed_help,
                 const std::string& beams_help);

}  // namespace shapetrack::tools
