// libFuzzer target: the YAML scenario loader (sim::LoadScenarioString).
//
// Properties checked on every input, beyond "no crash, no sanitizer report":
//  - a scenario comes back iff there are no errors, and every error names the file and says
//    something (a located, non-empty message);
//  - a scenario that validates round-trips: ResolvedYaml(spec) loads again without errors and
//    resolves to the same text (scenario.h's contract);
//  - nothing the loader accepts can trip Box2D's asserts: the world is built and, when the
//    sensors are small enough to keep the fuzzer fast, one scan period is simulated.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"

namespace {
using shapetrack::sim::LoadResult;

[[noreturn]] void Fail(const char* what, const LoadResult* r) {
  std::fprintf(stderr, "fuzz_scenario_loader: property violated: %s\n", what);
  if (r) {
    for (const auto& d : r->errors) std::fprintf(stderr, "  error: %s\n", d.ToString().c_str());
  }
  std::abort();
}

// Beams per scan period over all sensors and layers: the cost of one Step().
double BeamsPerScan(const shapetrack::sim::ScenarioSpec& spec) {
  double beams = 0.0;
  for (const auto& s : spec.sensors) {
    for (const auto& l : s.layers) beams += (l.max_azimuth - l.min_azimuth) / s.angular_step;
    beams += s.clutter_rate;
  }
  return beams;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const LoadResult r = shapetrack::sim::LoadScenarioString(text, "fuzz.yaml");
  if (r.scenario.has_value() != r.errors.empty()) Fail("scenario set iff no errors", &r);
  for (const auto& d : r.errors) {
    if (d.file != "fuzz.yaml" || d.message.empty()) Fail("error without file or message", &r);
    if (d.line < 0 || d.column < 0) Fail("negative line/column", &r);
  }
  if (!r.scenario) return 0;

  const std::string resolved = shapetrack::sim::ResolvedYaml(*r.scenario);
  const LoadResult again = shapetrack::sim::LoadScenarioString(resolved, "resolved.yaml");
  if (!again.scenario) {
    std::fprintf(stderr, "resolved YAML:\n%s\n", resolved.c_str());
    Fail("resolved YAML of a valid scenario does not load", &again);
  }
  if (shapetrack::sim::ResolvedYaml(*again.scenario) != resolved) Fail("resolved YAML not a fixed point", nullptr);

  // A validated scenario must build (Box2D asserts abort the process) and simulate.
  shapetrack::sim::Simulation sim(*r.scenario, 1);
  if (BeamsPerScan(*r.scenario) < 20000.0 && !sim.Done()) sim.Step();
  return 0;
}
