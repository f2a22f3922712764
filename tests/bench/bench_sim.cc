// Simulator speed on paper-2 (two LD-MRS at 25 Hz, 4 layers, 0.25 deg): beams cast per second
// and simulated seconds per wall second (target >= 100). One iteration = one scan period of
// both sensors; the scenario restarts when it ends (construction excluded from the timing).
#include <benchmark/benchmark.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "shapetrack/sim/recorder.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::sim {
namespace {

ScenarioSpec LoadOrThrow(const std::string& name) {
  const LoadResult r = LoadScenarioFile(std::string(SHAPETRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  if (!r.scenario) throw std::runtime_error("cannot load scenario " + name);
  return *r.scenario;
}

// range(0): 0 = Step() (a fresh frame per scan), 1 = StepInto() (buffers reused).
void RunScans(benchmark::State& state, const std::string& scenario) {
  const ScenarioSpec spec = LoadOrThrow(scenario);
  auto sim = std::make_unique<Simulation>(spec, 1);
  long beams = 0;
  double simulated = 0.0;
  long points = 0;
  SimFrame reused;
  for (auto _ : state) {
    if (sim->Done()) {
      state.PauseTiming();
      sim = std::make_unique<Simulation>(spec, 1);
      state.ResumeTiming();
    }
    SimFrame fresh;
    if (state.range(0) == 0) {
      fresh = sim->Step();
    } else {
      sim->StepInto(&reused);
    }
    const SimFrame& f = state.range(0) == 0 ? fresh : reused;
    for (const auto& s : f.scans) points += static_cast<long>(s.points.size());
    beams += sim->BeamsPerScan();
    simulated += sim->ScanPeriod();
    benchmark::DoNotOptimize(f);
  }
  state.counters["beams_per_s"] = benchmark::Counter(static_cast<double>(beams), benchmark::Counter::kIsRate);
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["points_per_scan"] = benchmark::Counter(static_cast<double>(points) / static_cast<double>(state.iterations()));
}

void BM_SimulatorBeams(benchmark::State& state) { RunScans(state, "paper-2"); }
BENCHMARK(BM_SimulatorBeams)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// A busier world: 6 parked/moving cars close to the sensors.
void BM_SimulatorBeamsParked(benchmark::State& state) { RunScans(state, "parked-pullout"); }
BENCHMARK(BM_SimulatorBeamsParked)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Whole `simulate` of paper-2 (20 s) into CSV/JSON text, without the disk write.
void BM_SimulatePaper2Recorded(benchmark::State& state) {
  const ScenarioSpec spec = LoadOrThrow("paper-2");
  for (auto _ : state) {
    Simulation sim(spec, 1);
    SimulationRecorder rec(sim, spec);
    SimFrame frame;
    while (!sim.Done()) {
      sim.StepInto(&frame);
      rec.Add(frame);
    }
    benchmark::DoNotOptimize(rec.ScansCsv().size());
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(spec.duration * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatePaper2Recorded)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace shapetrack::sim
