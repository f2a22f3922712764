#pragma once
// Progress of a run's scans for `run` and `video` (docs/montecarlo.md, "Threads, progress,
// throughput"): on a terminal the bar with ETA that `mc` draws (io/progress.h); nothing when
// stderr is a file or a pipe.
#include <memory>
#include <string>
#include <utility>

#include "shapetrack/eval/runner.h"
#include "shapetrack/io/progress.h"

namespace shapetrack::tools {

class ScanProgress {
 public:
  explicit ScanProgress(std::string command) : command_(std::move(command)) {}
  /// Points options.on_scan at this meter; it must outlive the run.
  void Attach(eval::RunOptions& options) {
    options.on_scan = [this](int done, int total) { Update(done, total); };
  }
  void Update(int done, int total) {
    if (!meter_)  // the total is known at the first scan; redrawn at most every 0.1 s
      meter_ = std::make_unique<io::ProgressMeter>(io::ProgressMeter::Mode::kTerminal, command_, "scans", total,
                                                   30, 0.1);
    meter_->Update(done);
  }

 private:
  std::string command_;
  std::unique_ptr<io::ProgressMeter> meter_;
};

}  // namespace shapetrack::tools
