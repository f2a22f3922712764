// `shapetrack validate FILE...`: checks scenarios; exit 0 if all are valid, 2 otherwise, with
// every problem printed as FILE:LINE:COL: key.path: message.
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "shapetrack/sim/scenario.h"

namespace shapetrack::tools {
namespace {

void AddValidate(CLI::App& app, int& exit_code) {
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("validate", "Check scenario files; list every problem");
  cmd->add_option("files", *files, "scenario YAML files")->required();
  cmd->callback([files, &exit_code]() {
    int bad = 0;
    for (const std::string& f : *files) {
      const sim::LoadResult r = sim::LoadScenarioFile(f);
      for (const auto& w : r.warnings) std::printf("%s (warning)\n", w.ToString().c_str());
      for (const auto& e : r.errors) std::printf("%s\n", e.ToString().c_str());
      if (r.scenario) {
        std::printf("%s: ok\n", f.c_str());
      } else {
        ++bad;
      }
    }
    std::fflush(stdout);
    exit_code = bad ? 2 : 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("validate", &shapetrack::tools::AddValidate);
