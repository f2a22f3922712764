// Merging the sweeps of several scanners into one time-ordered stream per sweep period.
//
// Every merged point remembers where it came from, (scan index, point index) into the input,
// so the pipeline can report which raw points it associated with a track.
#pragma once

#include <utility>
#include <vector>

#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::tracker {

/// The points of all scans of one sweep period, sorted by timestamp.
struct MergedScan {
  Scan scan;  ///< sensor = -1; start/end time span all inputs; points sorted by time
  /// source[i] = (scan index, point index) of scan.points[i] in the input vector.
  std::vector<std::pair<int, int>> source;
  int dropped_invalid_points = 0;  ///< non-finite or non-positive range / out-of-range points
};

/// True if every field of `p` is finite, its range is positive and not beyond `max_range`.
bool IsValidPoint(const ScanPoint& p, double max_range);

/// Merges `scans` by point timestamp (ties: scan index, then point index, so the order is
/// deterministic). Invalid points (IsValidPoint with the sensor's max_range, or the largest
/// max_range of `sensors` for an unknown sensor id) are dropped and counted.
MergedScan MergeScans(const std::vector<Scan>& scans, const std::vector<SensorInfo>& sensors);

}  // namespace shapetrack::tracker
