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

/// What a tracker's estimate describes the object by, for code that draws or scores estimates by
/// kind (render, the collision evaluator) without knowing tracker names.
enum class ShapeModel {
  kUnknown,    ///< not a tracker MakeObjectTracker makes
  kFreeForm,   ///< the paper's occupancy-grid shape: a map, a convex hull and a fixed anchor (grid)
  kBox,        ///< an oriented rectangle (box)
  kPoint,      ///< a point with velocity; no shape (kf, ekf)
};

/// The shape model of the tracker called `name`; kUnknown for a name not in TrackerNames().
ShapeModel ShapeModelOf(const std::string& name);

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
