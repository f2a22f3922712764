// The bytes `shapetrack simulate` will write for a scenario, estimated before anything is written
// (docs/reliability.md, "Output volume"). The per-row sizes and the returns per scan come from
// simulating a few probe scans spread over the scenario (SkipTo; a few ms); the truth rows are
// counted exactly from the truth times and the objects' appear/disappear times. objects.json and
// scenario.yaml are exact.
#pragma once

#include <cstdint>

#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::sim {

struct SimulationOutputEstimate {
  int frames = 0;                ///< scan periods of the scenario
  double scans_csv = 0.0;        ///< bytes
  double truth_csv = 0.0;
  double truth_rows = 0.0;       ///< exact: present bodies at every truth time
  double ego_csv = 0.0;
  double visibility_csv = 0.0;
  double objects_json = 0.0;     ///< exact
  double scenario_yaml = 0.0;    ///< exact
  double points_per_scan = 0.0;  ///< mean returns per scan over the probe scans (all sensors)
  /// Mean over the probe scans of the moving objects with at least one return (the targets a
  /// tracker gets an estimate of in that scan).
  double seen_targets_per_scan = 0.0;
  int targets = 0;               ///< moving objects (the targets of `run`)

  double Total() const {
    return scans_csv + truth_csv + ego_csv + visibility_csv + objects_json + scenario_yaml;
  }
};

/// Probes `probe_scans` scans (fewer if the scenario has fewer) of Simulation(spec, seed, rate).
/// Throws what Simulation's constructor throws for an unusable spec.
SimulationOutputEstimate EstimateSimulationOutput(const ScenarioSpec& spec, uint64_t seed, TruthRate rate,
                                                  int probe_scans = 5);

}  // namespace shapetrack::sim
