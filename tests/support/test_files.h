#pragma once
// Files in tests: the helpers every test executable wrote for itself before (one definition
// here, so a unity build of a test executable has no two of them).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace shapetrack::test {

/// The whole file, bytes as they are; empty if it cannot be opened.
inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An empty folder `<build>/test-tmp/<name>` (removed first if it exists).
inline std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(SHAPETRACK_BINARY_DIR) / "test-tmp" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace shapetrack::test
