// Helpers shared by the render commands (video, preview): a temporary run folder that removes
// itself, and the scenario's sensors/lanes copied into a LoadedRun for folders without run.json.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "shapetrack/render/run_record.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::tools {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder in " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Sensors and lanes of the scenario, for drawing FOVs and roads of a simulate-only folder.
inline void AddScenarioLayout(const sim::ScenarioSpec& spec, const sim::Simulation& sim, render::LoadedRun& rec) {
  if (rec.sensors.empty()) rec.sensors = sim.Sensors();
  if (rec.lanes.empty())
    for (const sim::LaneSpec& l : spec.lanes) rec.lanes.push_back({l.from, l.to, l.width});
  rec.scan_period = sim.ScanPeriod();
  if (!spec.name.empty()) rec.scenario = spec.name;
}

}  // namespace shapetrack::tools
