// libFuzzer target: the YAML scenario loader (sim::LoadScenarioString). The properties checked
// beyond "no crash, no sanitizer report" are in properties.h (CheckScenarioText).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem =
      shapetrack::fuzz::CheckScenarioText(std::string(reinterpret_cast<const char*>(data), size));
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_scenario_loader: property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
