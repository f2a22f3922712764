// Segmentation of one merged sweep: ground removal, then polar DBSCAN into segments.
//
// Ground: the pipeline never reads simulator labels. A beam of elevation e leaving a scanner
// mounted at height z with pitch q has height z + d * tan(q + e) at horizontal range d; on flat
// ground a return whose computed height is below `max_height` is ground (or a kerb) and dropped.
// Only downward beams can satisfy this, so upper layers are never dropped. The layer elevations
// and mount height/pitch come from SensorInfo (LD-MRS defaults).
#pragma once

#include <string>
#include <vector>

#include "shapetrack/tracker/pipeline/dbscan.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::tracker {

class OptionVisitor;  // option_fields.h

struct GroundOptions {
  bool enabled = true;
  double max_height = 0.2;  ///< m; returns computed below this height are ground

  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

/// Height above flat ground of the return `p` as its scanner's geometry says (layer elevation,
/// mount height and pitch); +inf if the layer is unknown to `sensor`.
double ReturnHeight(const ScanPoint& p, const SensorInfo& sensor);

/// True if `p` is a ground return under `options` (false when disabled).
bool IsGroundReturn(const ScanPoint& p, const SensorInfo& sensor, const GroundOptions& options);

/// One cluster of points of a sweep.
struct Segment {
  std::vector<int> indices;  ///< indices into the sweep's point vector, increasing
  Vec2 centroid = Vec2::Zero();
  double time = 0.0;         ///< mean timestamp of the points
};

struct SegmentationOptions {
  GroundOptions ground;
  DbscanOptions dbscan;
  int min_segment_points = 2;  ///< smaller clusters (and DBSCAN noise) are dropped as clutter

  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

struct SegmentationResult {
  std::vector<Segment> segments;   ///< ordered by their first point index
  std::vector<bool> ground;        ///< per input point
  int num_ground = 0;
  int num_noise = 0;               ///< non-ground points in no segment
};

SegmentationResult SegmentSweep(const std::vector<ScanPoint>& points,
                                const std::vector<SensorInfo>& sensors,
                                const SegmentationOptions& options);

}  // namespace shapetrack::tracker
