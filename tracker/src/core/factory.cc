#include "shapetrack/tracker/core/factory.h"

#include <algorithm>
#include <stdexcept>

#include "shapetrack/tracker/baselines/box_tracker.h"
#include "shapetrack/tracker/grid/grid_tracker.h"
#include "shapetrack/tracker/baselines/kalman.h"

namespace shapetrack::tracker {

std::vector<std::string> TrackerNames() { return {"grid", "kf", "ekf", "box"}; }

ShapeModel ShapeModelOf(const std::string& name) {
  if (name == "grid") return ShapeModel::kFreeForm;
  if (name == "box") return ShapeModel::kBox;
  if (name == "kf" || name == "ekf") return ShapeModel::kPoint;
  return ShapeModel::kUnknown;
}

std::unique_ptr<ObjectTracker> MakeObjectTracker(const std::string& name,
                                                 const TrackerOptions& options, uint64_t seed,
                                                 int track_id, const std::vector<SensorInfo>& sensors) {
  if (name == "grid") return std::make_unique<GridTracker>(options.grid, seed, track_id, sensors);
  if (name == "kf")
    return std::make_unique<MeanPointKalman>(MeanPointKalman::Model::kConstantVelocity,
                                             options.kalman, track_id);
  if (name == "ekf")
    return std::make_unique<MeanPointKalman>(MeanPointKalman::Model::kCtrv, options.kalman,
                                             track_id);
  if (name == "box") {
    BoxTrackerOptions box = options.box;
    if (box.sensor_origins.empty()) {
      int max_id = -1;
      for (const SensorInfo& s : sensors) max_id = std::max(max_id, s.id);
      box.sensor_origins.assign(static_cast<std::size_t>(max_id + 1), Vec2::Zero());
      for (const SensorInfo& s : sensors)
        if (s.id >= 0) box.sensor_origins[static_cast<std::size_t>(s.id)] = s.vehicle_T_sensor.Translation();
    }
    return std::make_unique<BoxTracker>(box, track_id);
  }
  std::string known;
  for (const std::string& n : TrackerNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown tracker '" + name + "' (known: " + known + ")");
}

}  // namespace shapetrack::tracker
