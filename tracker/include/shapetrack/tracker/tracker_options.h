// The options of every tracker in one aggregate, as the harness hands them around.
#pragma once

#include <string>

#include "shapetrack/tracker/box_tracker.h"
#include "shapetrack/tracker/grid_tracker.h"
#include "shapetrack/tracker/kalman.h"

namespace shapetrack::tracker {

struct TrackerOptions {
  GridTrackerOptions grid;
  KalmanOptions kalman;
  BoxTrackerOptions box;

  /// Every member's Validate() with its key prefixed ("grid.alpha: ..."); empty if valid.
  std::string Validate() const;
};

}  // namespace shapetrack::tracker
