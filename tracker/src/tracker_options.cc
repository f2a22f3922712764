#include "shapetrack/tracker/tracker_options.h"

#include <sstream>

namespace shapetrack::tracker {

namespace {
// "a: x; b: y" -> "prefix.a: x; prefix.b: y"
void AppendPrefixed(std::string& out, const std::string& prefix, const std::string& errors) {
  std::size_t start = 0;
  while (start < errors.size()) {
    std::size_t end = errors.find("; ", start);
    if (end == std::string::npos) end = errors.size();
    if (!out.empty()) out += "; ";
    out += prefix + "." + errors.substr(start, end - start);
    start = end + 2;
  }
}
}  // namespace

std::string TrackerOptions::Validate() const {
  std::string out;
  AppendPrefixed(out, "grid", grid.Validate());
  AppendPrefixed(out, "kalman", kalman.Validate());
  AppendPrefixed(out, "box", box.Validate());
  return out;
}

}  // namespace shapetrack::tracker
