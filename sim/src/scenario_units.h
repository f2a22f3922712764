// Private to sim/src/scenario_*.cc: what the scenario reader and writer must agree on.
#pragma once

#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::sim::internal {

using tracker::kPi;
/// Radians per degree. The reader multiplies *_deg values by it and the writer divides by it,
/// so a resolved file reads back to the same doubles (scenario_write.cc, Deg()).
constexpr double kDeg = kPi / 180.0;

}  // namespace shapetrack::sim::internal
