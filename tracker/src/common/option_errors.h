// Private helper of the tracker's XxxOptions::Validate() functions: nested options report their
// problems with the member's key path in front, so a caller sees the whole path
// ("segmentation.dbscan.radial_eps: must be a positive number").
#pragma once

#include <cstddef>
#include <string>

namespace shapetrack::tracker {

/// Appends the problems of a member, "a: x; b: y", to `out` as "prefix.a: x; prefix.b: y"
/// (joined to what `out` already holds with "; "). Empty `errors` appends nothing.
inline void AppendPrefixed(std::string& out, const std::string& prefix, const std::string& errors) {
  std::size_t start = 0;
  while (start < errors.size()) {
    std::size_t end = errors.find("; ", start);
    if (end == std::string::npos) end = errors.size();
    if (!out.empty()) out += "; ";
    out += prefix + "." + errors.substr(start, end - start);
    start = end + 2;
  }
}

}  // namespace shapetrack::tracker
