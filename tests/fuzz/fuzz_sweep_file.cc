// libFuzzer target: sweep files (`mc --sweep-file`), `--sweep` arguments and key-path overrides
// (eval/scenario_sweep.h, sim OverrideScenarioText). Properties in properties.h (CheckSweepBytes).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = shapetrack::fuzz::CheckSweepBytes(data, size);
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_sweep_file: property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
