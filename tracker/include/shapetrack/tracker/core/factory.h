// Creates single-object trackers by name, for the harness and the command line.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shapetrack/tracker/core/object_tracker.h"
#include "shapetrack/tracker/core/tracker_options.h"

namespace shapetrack::tracker {

/// Names MakeObjectTracker accepts, in a fixed order: "grid", "kf", "ekf", "box".
std::vector<std::string> TrackerNames();

/// Throws std::invalid_argument for an unknown name (the message lists the known ones) or
/// invalid options. `seed` is only used by randomized trackers (grid).
/// `sensors` is the sensor geometry, one home for every tracker that models the rays (grid: the
/// hit ellipses and free space; box: the corner nearest the scanner), given identically by the
/// oracle and the pipeline association.
std::unique_ptr<ObjectTracker> MakeObjectTracker(const std::string& name,
                                                 const TrackerOptions& options, uint64_t seed,
                                                 int track_id,
                                                 const std::vector<SensorInfo>& sensors = {});

}  // namespace shapetrack::tracker
