#include "shapetrack/tracker/factory.h"

#include <stdexcept>

#include "shapetrack/tracker/box_tracker.h"
#include "shapetrack/tracker/grid_tracker.h"
#include "shapetrack/tracker/kalman.h"

namespace shapetrack::tracker {

std::vector<std::string> TrackerNames() { return {"grid", "kf", "ekf", "box"}; }

std::unique_ptr<ObjectTracker> MakeObjectTracker(const std::string& name,
                                                 const TrackerOptions& options, uint64_t seed,
                                                 int track_id) {
  if (name == "grid") return std::make_unique<GridTracker>(options.grid, seed, track_id);
  if (name == "kf")
    return std::make_unique<MeanPointKalman>(MeanPointKalman::Model::kConstantVelocity,
                                             options.kalman, track_id);
  if (name == "ekf")
    return std::make_unique<MeanPointKalman>(MeanPointKalman::Model::kCtrv, options.kalman,
                                             track_id);
  if (name == "box") return std::make_unique<BoxTracker>(options.box, track_id);
  std::string known;
  for (const std::string& n : TrackerNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown tracker '" + name + "' (known: " + known + ")");
}

}  // namespace shapetrack::tracker
