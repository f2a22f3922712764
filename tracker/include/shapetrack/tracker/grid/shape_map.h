// One object-local shape map M (Sec. IV-B1, Eq. 13-17) with the grid tracker's inverse sensor
// model, outside the particle filter: the map that the grid tracker keeps per track when
// `shared_map` is set, and the shadow map the harness builds at the true object pose to measure
// what the map model allows with perfect poses (the mapping ceiling, docs/accuracy.md).
//
// Insert() adds one scan: every hit spreads its log-odds over the cells of its uncertainty
// ellipse (Fig. 4, HitKernelBank, Eq. 17; insert_sigmas = 0: the hit's own cell). With
// `free_space` (the paper's future work, Sec. IV-C) the cells a ray crossed before its hit get
// negative evidence: from `free_margin` before the hit back over `free_length`, clamped at
// log_odds_min (the floor). Per ray, or with `per_scan_updates` at most once per cell and scan,
// a hit before a miss. Each cell is written once per scan (order-independent). Extract() gives
// the abstract shapes of Sec. V.
#pragma once

#include <vector>

#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/grid/grid_tracker.h"
#include "shapetrack/tracker/grid/occupancy_grid.h"

namespace shapetrack::tracker {

/// The inverse sensor model's kernel parameters of the grid tracker's options.
HitKernelOptions KernelOptionsOf(const GridTrackerOptions& options);

/// The map model the grid tracker uses with these options: with per-particle maps
/// (shared_map = false) one ellipse inserts and weighs, per ray, without free space.
GridTrackerOptions MapModelOf(const GridTrackerOptions& options);

/// One return as the map sees it, in the map frame (origin: the anchor; x axis: the yaw), m.
struct MapRay {
  Vec2 hit = Vec2::Zero();     ///< the measured point
  Vec2 origin = Vec2::Zero();  ///< the scanner that measured it
  double range = 0.0;          ///< measured range (for the across-ray sigma); <= 0: |hit - origin|
};

/// The abstract shapes of a map (Sec. V), in the frame `frame_T_map` that Extract was given.
struct MapShape {
  GridShape grid;       ///< probabilities cropped to the written cells
  Polygon hull;         ///< convex hull of the cells with P >= hull_threshold (CCW)
  OrientedBox box;      ///< their bounding box along the map's x axis (the yaw)
  bool has_cells = false;  ///< some cell is at or above the threshold
  /// Centre of that bounding box in the map frame: the measurement of the offset C (Eq. 24).
  Vec2 box_center_map = Vec2::Zero();
};

/// Shape of `grid` (cell edge `cell_size`) placed at `frame_T_map`: the written cells as
/// probabilities (`prob_of_raw`: P(m) of raw log-odds v at index v - lo), and the hull and box
/// of the cells whose raw log-odds are >= `threshold_raw`.
MapShape ExtractShape(const LogOddsGrid& grid, double cell_size, int16_t threshold_raw,
                      const Pose2& frame_T_map);

class ShapeMap {
 public:
  /// Uses the map fields of `options` (cell_size, hit_probability, log-odds clamp, range_sigma,
  /// bearing_sigma, insert_sigmas, free_space and its parameters, hull_threshold).
  /// `share_tiles`: copies of grid() share tiles copy-on-write (LogOddsGrid).
  explicit ShapeMap(const GridTrackerOptions& options, bool share_tiles = true);

  /// Adds one scan (Eq. 17; free space if enabled). Rays with non-finite values are skipped.
  void Insert(const std::vector<MapRay>& rays);

  /// The occupancy: hits and (with free space) misses. The shapes come from it.
  const LogOddsGrid& grid() const { return grid_; }
  /// What the particles are weighed against (likelihood_map): grid(), the hits alone (raw
  /// log-odds as grid()), or the hit counts (raw value = number of hits, up to kMaxHitCount).
  const LogOddsGrid& weigh_grid() const { return weigh_ == &grid_ ? grid_ : *weigh_; }
  static constexpr int16_t kMaxHitCount = 32000;
  LogOddsGrid& mutable_grid() { return grid_; }
  HitKernelBank& kernels() { return kernels_; }
  /// Abstract shapes at `frame_T_map` with the options' hull threshold.
  MapShape Extract(const Pose2& frame_T_map) const;
  int scans() const { return scans_; }

 private:
  GridTrackerOptions opt_;
  LogOddsGrid grid_;
  LogOddsGrid hits_;   ///< likelihood_map kHits: positive evidence only (log-odds)
  LogOddsGrid counts_; ///< likelihood_map kHitCounts: hits per cell
  const LogOddsGrid* weigh_ = &grid_;
  HitKernelBank kernels_;
  int16_t lo_ = 0, hi_ = 0, free_inc_ = 0, hull_raw_ = 0;
  int scans_ = 0;
};


}  // namespace shapetrack::tracker
