// libFuzzer target: every run-folder reader (report, video, mc-merge, Python bindings).
// Properties in properties.h (CheckRunFolderBytes): the first byte picks the reader.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = shapetrack::fuzz::CheckRunFolderBytes(data, size);
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_run_folder: property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
