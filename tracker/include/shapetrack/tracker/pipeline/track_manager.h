// Association of segments to tracks and the life cycle of tracks (births, confirmation,
// deletion, static/moving classification), for one kind of ObjectTracker.
//
// Per sweep (Step):
//  1. Every track's shape is predicted to the sweep time: the points of its hits over the last
//     `shape_memory_time` (plus its hull), kept in a dead-reckoned world frame, are moved with the
//     track's estimated velocity over ground and brought into the current vehicle frame. Tracks
//     still in the two-step initialization have no velocity: the gate grows with
//     `tentative_max_speed * dt` instead; coasting tracks grow it with `coast_gate_rate`.
//  2. Shape gating: a segment point supports a track if it lies within the track's gate of the
//     predicted shape (distance to the nearest shape point, 0 inside the predicted hull). A
//     segment that substantially touches several initialized tracks (two cars merged by DBSCAN)
//     is split, point by point, by the nearest predicted shape.
//  3. Global nearest neighbour (Sec. III): Hungarian assignment of segments to tracks with
//     cost = mean clipped point-to-shape distance, only for gated pairs.
//  4. Segments left over that are still gated by a track are merged into that track's points
//     (an object split in two by an occluder stays one track); the rest start tracks, pieces
//     closer than `birth_merge_distance` together.
//  5. Each track is predicted to the mean timestamp of its points (or the sweep time on a miss)
//     and updated; its tracker does the two-step initialization (Sec. V).
//  6. M-of-N confirmation; deletion after `max_coast_time` without points, when a missed track's
//     reference leaves every scanner's field of view, or a tentative track misses twice.
//  7. Moving vs static from the track's motion over ground (speed and displacement since birth,
//     with hysteresis, and the aperture rule for line-like segments), so static obstacles never
//     become moving tracks.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/object_tracker.h"
#include "shapetrack/tracker/core/scan.h"
#include "shapetrack/tracker/pipeline/segment.h"

namespace shapetrack::tracker {

class OptionVisitor;  // option_fields.h

struct GatingOptions {
  double base_distance = 0.6;        ///< m, gate of a well-known track (point-to-shape distance)
  double sigma_factor = 3.0;         ///< gate += this * sqrt(largest position variance)
  double max_distance = 3.0;         ///< m, upper bound of every gate
  double tentative_max_speed = 40.0; ///< m/s over ground an uninitialized track may move
  /// m/s: a track without points grows its gate by this per second since its last points
  /// (partial occlusion before a full one biases the speed; the object reappears off-prediction).
  double coast_gate_rate = 5.0;
  double min_inlier_fraction = 0.5;  ///< of a segment's points inside the gate, to be gated
  bool split_segments = true;        ///< split a segment shared by several initialized tracks
  /// A track "touches" a segment with this fraction of the segment's points, or of the
  /// points of the track's last hit if that is smaller, inside its gate ...
  double split_min_fraction = 0.2;
  int split_min_points = 2;          ///< ... and at least this many points in its gate
  int max_shape_points = 256;        ///< shape points per track and hit (deterministic thinning)
  /// s: the predicted shape is made of the points of the hits of this last stretch of time, so
  /// parts hidden now (occluder, grazing sides) still gate their object.
  double shape_memory_time = 1.0;

  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

struct TrackManagementOptions {
  int min_birth_points = 3;       ///< segments with fewer points start no track
  /// m; new segments of one sweep closer than this (nearest points) start one track together
  /// (a truck's cab and box, a car cut by an occluder at first sight). 0 = off.
  double birth_merge_distance = 2.5;
  int confirm_hits = 3;           ///< confirmed after this many sweeps with points ...
  int confirm_window = 5;         ///< ... within its first this many sweeps, else deleted
  int tentative_max_misses = 2;   ///< consecutive misses that delete an unconfirmed track
  /// A tentative track with its confirm_hits whose tracker is still initializing (e.g. the grid
  /// tracker's init_window) waits up to this many sweeps more before it is deleted.
  int max_init_sweeps = 25;
  double max_coast_time = 1.5;    ///< s without points that delete a confirmed track
  /// rad; a missed track whose reference is not at least this far inside some scanner's FOV
  /// is deleted (it is leaving: a visible part near the edge would have given points).
  double fov_margin = 0.05;
  double range_margin = 5.0;      ///< m beyond max_range that still counts as inside
  /// A younger track whose reference lies inside an older track's hull or within this distance
  /// of its reference is a duplicate and deleted.
  double duplicate_distance = 0.5;

  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

struct MotionClassOptions {
  double moving_speed = 0.8;      ///< m/s over ground to become moving ...
  double min_displacement = 1.5;  ///< m ... having moved this far over ground since birth ...
  int min_moving_updates = 3;     ///< ... for this many consecutive initialized updates
  double static_speed = 0.3;      ///< m/s; a moving track below this ...
  int min_static_updates = 25;    ///< ... for this many consecutive updates becomes static
  double max_moving_extent = 25.0;///< m; segments longer than this (walls, kerbs) never move
  /// Aperture rule: a line-like segment (thinner than line_max_width across its main axis and
  /// longer than line_min_length along it, e.g. a piece of wall seen at a grazing angle) only
  /// counts as moving if its velocity across the line exceeds moving_speed: motion along a
  /// straight line cannot be observed, and a static wall piece seems to move with the ego.
  double line_max_width = 0.3;    ///< m
  double line_min_length = 1.5;   ///< m
  /// Updates with points from fewer distinct beams than this carry no motion evidence.
  int min_beams = 3;
  /// s; the points' own centroid must move at moving_speed over this window too (a tracker
  /// that diverged, or a wall piece riding along with the ego, does not pass both tests).
  double motion_window = 0.5;
  /// Registration test: this sweep's points (thinned to registration_points) against the points
  /// of the hit ~motion_window ago, mean nearest distance clipped at registration_clip (m). An
  /// update is no evidence of motion if the points fit those past points left in place within
  /// registration_static_distance (m), or if moving the past points with the track's velocity
  /// (or its points' centroid velocity) does not fit better by the factor registration_ratio.
  /// A static car passed at close range shows a sliding visible part (its centroid and a
  /// mean-point filter "move"), but its points stay put; a moving object's faces across its
  /// motion are |v| dt (>= 0.4 m at moving_speed) away from their past places.
  int registration_points = 64;
  double registration_clip = 1.0;
  double registration_static_distance = 0.2;
  double registration_ratio = 0.8;

  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

/// Creates the tracker of a new track.
using TrackerFactory = std::function<std::unique_ptr<ObjectTracker>(int track_id, uint64_t seed)>;

/// One track's state as the manager reports it after a Step.
struct ManagedTrackView {
  int id = -1;
  bool confirmed = false;
  bool moving = false;
  bool updated = false;            ///< points were associated in the last Step
  TrackEstimate estimate;
  std::vector<int> point_indices;  ///< indices into the Step's point vector, increasing
};

class TrackManager {
 public:
  /// Throws std::invalid_argument if an option is invalid or `factory` is empty.
  TrackManager(TrackerFactory factory, const GatingOptions& gating,
               const TrackManagementOptions& management, const MotionClassOptions& motion,
               std::vector<SensorInfo> sensors, uint64_t seed);
  ~TrackManager();
  TrackManager(TrackManager&&) noexcept;
  TrackManager& operator=(TrackManager&&) noexcept;

  /// One sweep: `points` (vehicle frame at each point's time), their `segments`, the sweep
  /// reference time and the ego motion over the sweep period. Returns the live tracks in id order.
  std::vector<ManagedTrackView> Step(const std::vector<ScanPoint>& points,
                                     const std::vector<Segment>& segments, double sweep_time,
                                     const EgoMotion& ego);

  /// Live tracks after the last Step, in id order.
  const std::vector<ManagedTrackView>& tracks() const;
  /// Ids handed out so far (ids are never reused).
  int num_ids() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shapetrack::tracker
