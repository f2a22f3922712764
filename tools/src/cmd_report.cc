// `shapetrack report DIR`: rebuilds DIR/report.html from a run folder (`shapetrack run`) or a
// Monte-Carlo folder (`shapetrack mc`, recognised by runs.csv), one self-contained HTML file.
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "shapetrack/render/report.h"

namespace shapetrack::tools {
namespace {

struct ReportArgs {
  std::string dir;
  int snapshots = 4;
};

void AddReport(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "Rebuild DIR/report.html from a run or Monte-Carlo folder");
  cmd->add_option("dir", args->dir, "run folder (shapetrack run) or Monte-Carlo folder (shapetrack mc)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--snapshots", args->snapshots, "snapshot moments per tracked object in a run report (first track, last scan, leaving the FOV or occluded, middle; each with a zoom on the object)")
      ->capture_default_str()
      ->check(CLI::Range(0, 32));
  cmd->callback([args, &exit_code]() {
    render::ReportOptions options;
    options.snapshots = args->snapshots;
    if (render::IsMonteCarloDir(args->dir)) render::WriteMonteCarloReport(args->dir, options);
    else render::WriteRunReport(args->dir, options);
    std::fprintf(stderr, "report: %s/report.html\n", args->dir.c_str());
    exit_code = 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("report", &shapetrack::tools::AddReport);
