// Subcommand registry of the `shapetrack` program. Each cmd_*.cc defines one subcommand and
// registers it with SHAPETRACK_COMMAND; main() adds them to the CLI11 app in name order.
//
// Exit codes: 0 success, 1 runtime failure, 2 bad input (invalid scenario, malformed file,
// bad arguments).
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

namespace shapetrack::tools {

/// Adds a subcommand to `app`; the subcommand's callback stores its exit code in `exit_code`.
using CommandRegistrar = void (*)(CLI::App& app, int& exit_code);

int RegisterCommand(const char* name, CommandRegistrar registrar);

/// Thrown by a command for bad input; main prints what() and exits with 2.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a command refuses options: throws BadInput("<command>: <errors>") if `errors` (an
/// options struct's Validate() text, "key.path: message; ...") is not empty.
inline void RequireValid(const std::string& command, const std::string& errors) {
  if (!errors.empty()) throw BadInput(command + ": " + errors);
}

}  // namespace shapetrack::tools

#define SHAPETRACK_COMMAND_CAT2(a, b) a##b
#define SHAPETRACK_COMMAND_CAT(a, b) SHAPETRACK_COMMAND_CAT2(a, b)
#define SHAPETRACK_COMMAND(name, registrar)                                         \
  static const int SHAPETRACK_COMMAND_CAT(shapetrack_command_, __LINE__) [[maybe_unused]] = \
      ::shapetrack::tools::RegisterCommand(name, registrar)
