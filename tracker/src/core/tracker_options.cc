#include "shapetrack/tracker/core/tracker_options.h"

#include "common/option_errors.h"

namespace shapetrack::tracker {

std::string TrackerOptions::Validate() const {
  std::string out;
  AppendPrefixed(out, "grid", grid.Validate());
  AppendPrefixed(out, "kalman", kalman.Validate());
  AppendPrefixed(out, "box", box.Validate());
  return out;
}

}  // namespace shapetrack::tracker
