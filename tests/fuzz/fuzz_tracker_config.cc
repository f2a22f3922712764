// libFuzzer target: the tracker config file (`--tracker-config FILE`, sim/tracker_config.h).
// Properties in properties.h (CheckTrackerConfigText).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem =
      shapetrack::fuzz::CheckTrackerConfigText(std::string(reinterpret_cast<const char*>(data), size));
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_tracker_config: property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
