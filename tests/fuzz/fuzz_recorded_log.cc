// libFuzzer target: eval::ReadRecordedLog, the scans.csv + ego.csv reader of `shapetrack track`
// (files on disk, as the command reads them). Properties in properties.h
// (CheckRecordedLogBytes): input "SCANS\x1eEGO".
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = shapetrack::fuzz::CheckRecordedLogBytes(data, size);
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_recorded_log: property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
