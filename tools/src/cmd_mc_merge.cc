// `shapetrack mc-merge DIR... --out OUT`: merges the shard folders of one Monte-Carlo batch into
// exactly the result of the unsharded batch (docs/montecarlo.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "output_lock.h"
#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/scenario_sweep.h"
#include "shapetrack/render/report.h"

namespace shapetrack::tools {
namespace {

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool partial = false;
};

void AddMcMerge(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "mc-merge", "Merge Monte-Carlo shard folders into the result of the unsharded batch");
  cmd->add_option("dirs", args->dirs, "shard folders (written by mc --shard I/N)")->required();
  cmd->add_option("--out", args->out, "merged output folder")->required();
  cmd->add_flag("--partial", args->partial, "merge even if runs are missing");
  cmd->callback([args, &exit_code]() {
    // A shard folder that an mc still writes is refused, not merged half-done. The shards are
    // checked before the output is locked, so merging into one of them stays possible.
    for (const std::string& d : args->dirs) eval::RequireFolderNotLocked(d);
    if (eval::IsSweepFolder(args->dirs.front())) {  // shards of a sweep: point by point
      const auto lock = LockOutputFolder(args->out, "mc-merge", "sweep");
      eval::MergeSweep(args->dirs, args->out, args->partial);
      for (const std::string& p : eval::SweepPointFolders(args->out)) render::WriteMonteCarloReport(args->out + "/" + p);
      render::WriteSweepReport(args->out);
      std::fprintf(stderr, "mc-merge: %zu sweep folders -> %s\n", args->dirs.size(), args->out.c_str());
      exit_code = 0;
      return;
    }
    const auto lock = LockOutputFolder(args->out, "mc-merge", "mc");
    eval::MergeMonteCarlo(args->dirs, args->out, args->partial);
    render::WriteMonteCarloReport(args->out);
    std::fprintf(stderr, "mc-merge: %zu folders -> %s\n", args->dirs.size(), args->out.c_str());
    exit_code = 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("mc-merge", &shapetrack::tools::AddMcMerge);
