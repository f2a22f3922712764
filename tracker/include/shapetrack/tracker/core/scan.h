// Sensor data as a laser scanner driver delivers it: the tracker's input contract.
// Nothing here knows about the simulator; a real LD-MRS log converts to these types.
#pragma once

#include <cstdint>
#include <vector>

#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::tracker {

/// One laser return.
struct ScanPoint {
  double time = 0.0;     ///< s, the point's own timestamp (the mirror sweeps during a scan)
  int sensor = 0;        ///< index of the scanner that measured it
  int layer = 0;         ///< 0 = lowest layer ... 3 = topmost layer (LD-MRS)
  double azimuth = 0.0;  ///< rad, measured bearing in the sensor frame
  double range = 0.0;    ///< m, measured range
  Vec2 p_vehicle = Vec2::Zero();  ///< measured point in the vehicle frame at `time`
  // Multi-echo read-out (LD-MRS): a beam may return up to three echoes, in range order.
  int echo = 0;             ///< 0 = first echo of its beam and layer, 1 = second, 2 = third
  double echo_width = 0.0;  ///< m, echo pulse width above the receiver threshold (0: unknown)
  int flags = 0;            ///< device flags: 0x01 transparent (another echo follows),
                            ///< 0x02 clutter, 0x04 ground, 0x08 dirt (SICK driver's point type)
};

/// One sweep of one scanner (or the merge of several scanners' sweeps).
struct Scan {
  int sensor = 0;          ///< scanner index; -1 for a merged scan
  double start_time = 0.0; ///< s
  double end_time = 0.0;   ///< s
  std::vector<ScanPoint> points;
};

/// Ego motion over an interval as a localization module reports it: speed along the vehicle
/// x axis and yaw rate, both over ground, assumed constant over [start_time, end_time].
struct EgoMotion {
  double start_time = 0.0;
  double end_time = 0.0;
  double speed = 0.0;     ///< m/s
  double yaw_rate = 0.0;  ///< rad/s
};

/// Static description of a mounted scanner, as needed by segmentation and track management.
struct SensorInfo {
  int id = 0;
  Pose2 vehicle_T_sensor;        ///< mount pose in the vehicle frame
  double min_azimuth = -0.96;    ///< rad, widest horizontal FOV of any layer (sensor frame)
  double max_azimuth = 0.96;     ///< rad
  double max_range = 300.0;      ///< m
  double range_sigma = 0.1;      ///< m, 1-sigma range noise
  double azimuth_sigma = 0.0022; ///< rad, 1-sigma bearing noise (incl. beam width)
  // Vertical geometry, for telling ground returns apart (segment.h): a beam of layer l hits
  // height mount_height + d * tan(pitch + layer_elevation[l]) at horizontal range d.
  double mount_height = 0.5;     ///< m above flat ground
  double pitch = 0.0;            ///< rad, positive tilts the beams up
  /// rad per layer index (0 = lowest); LD-MRS: -1.2, -0.4, +0.4, +1.2 deg.
  std::vector<double> layer_elevation = {-0.020943951, -0.006981317, 0.006981317, 0.020943951};
  /// A spinning 360-degree sensor (min_azimuth -pi, max_azimuth pi, within a beam step): its
  /// field of view has no border, so nothing it sees is cut by one, and the seam at +-pi where
  /// its sweep starts and ends is not an edge of its view.
  bool FullCircle() const { return max_azimuth - min_azimuth >= 2.0 * 3.14159265358979323846 - 0.02; }
};

}  // namespace shapetrack::tracker
