#include "shapetrack/tracker/pipeline/scan_merge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace shapetrack::tracker {

bool IsValidPoint(const ScanPoint& p, double max_range) {
  return std::isfinite(p.time) && std::isfinite(p.azimuth) && std::isfinite(p.range) &&
         std::isfinite(p.p_vehicle.x()) && std::isfinite(p.p_vehicle.y()) && p.range > 0.0 &&
         p.range <= max_range;
}

MergedScan MergeScans(const std::vector<Scan>& scans, const std::vector<SensorInfo>& sensors) {
  double fallback_range = 0.0;
  for (const SensorInfo& s : sensors) fallback_range = std::max(fallback_range, s.max_range);
  if (sensors.empty()) fallback_range = std::numeric_limits<double>::infinity();
  auto max_range_of = [&](int id) {
    for (const SensorInfo& s : sensors)
      if (s.id == id) return s.max_range;
    return fallback_range;
  };

  MergedScan out;
  out.scan.sensor = -1;
  bool have_time = false;
  std::vector<std::pair<int, int>> source;
  for (std::size_t si = 0; si < scans.size(); ++si) {
    const Scan& scan = scans[si];
    if (std::isfinite(scan.start_time) && std::isfinite(scan.end_time)) {
      if (!have_time) {
        out.scan.start_time = scan.start_time;
        out.scan.end_time = scan.end_time;
        have_time = true;
      } else {
        out.scan.start_time = std::min(out.scan.start_time, scan.start_time);
        out.scan.end_time = std::max(out.scan.end_time, scan.end_time);
      }
    }
    for (std::size_t pi = 0; pi < scan.points.size(); ++pi) {
      const ScanPoint& p = scan.points[pi];
      if (!IsValidPoint(p, max_range_of(p.sensor))) {
        ++out.dropped_invalid_points;
        continue;
      }
      source.emplace_back(static_cast<int>(si), static_cast<int>(pi));
    }
  }
  // Stable sort by timestamp; ties keep (scan index, point index) order.
  std::vector<std::size_t> order(source.size());
  std::iota(order.begin(), order.end(), 0);
  auto point = [&](std::size_t k) -> const ScanPoint& {
    return scans[source[k].first].points[source[k].second];
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return point(a).time < point(b).time; });
  out.scan.points.reserve(order.size());
  out.source.reserve(order.size());
  for (std::size_t k : order) {
    out.scan.points.push_back(point(k));
    out.source.push_back(source[k]);
  }
  return out;
}

}  // namespace shapetrack::tracker
