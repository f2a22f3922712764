// libFuzzer target: the scans.csv / ego.csv reader behind `shapetrack track --scans --ego`.
// Properties in properties.h (CheckCsvBytes): the first byte picks the file kind.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = shapetrack::fuzz::CheckCsvBytes(data, size);
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_scans_csv: property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
