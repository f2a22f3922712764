#include "shapetrack/tracker/pipeline/track_manager.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <deque>
#include <functional>
#include <set>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shapetrack/tracker/core/option_fields.h"
#include "shapetrack/tracker/core/validation.h"
#include "shapetrack/tracker/pipeline/assignment.h"
#include "shapetrack/tracker/common/random.h"

namespace shapetrack::tracker {
namespace {

// The checks the three option structs share, each recording into one OptionErrors.
// Distance from p to a simple polygon: 0 inside, else to the nearest edge.
double PolygonDistance(const Vec2& p, const std::vector<Vec2>& poly) {
  const std::size_t n = poly.size();
  if (n < 3) return std::numeric_limits<double>::infinity();
  bool inside = false;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[j];
    const Vec2& b = poly[i];
    if ((b.y() > p.y()) != (a.y() > p.y()) &&
        p.x() < (a.x() - b.x()) * (p.y() - b.y()) / (a.y() - b.y()) + b.x())
      inside = !inside;
    const Vec2 e = b - a;
    const double len2 = e.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + u * e - p).norm());
  }
  return inside ? 0.0 : best;
}

// Keeps at most `max` elements, evenly spread (deterministic).
std::vector<Vec2> Thin(std::vector<Vec2> v, int max) {
  if (static_cast<int>(v.size()) <= max) return v;
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(max));
  for (int k = 0; k < max; ++k)
    out.push_back(v[static_cast<std::size_t>(static_cast<double>(k) * v.size() / max)]);
  return out;
}

struct Box2 {
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity());
  Vec2 hi = Vec2::Constant(-std::numeric_limits<double>::infinity());
  void Add(const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool Overlaps(const Box2& o, double margin) const {
    return lo.x() - margin <= o.hi.x() && o.lo.x() <= hi.x() + margin &&
           lo.y() - margin <= o.hi.y() && o.lo.y() <= hi.y() + margin;
  }
};

// Bounds of the points `idx` of `points`.
Box2 Bounds(const std::vector<ScanPoint>& points, const std::vector<int>& idx) {
  Box2 b;
  for (int i : idx) b.Add(points[static_cast<std::size_t>(i)].p_vehicle);
  return b;
}

}  // namespace

std::string GatingOptions::Validate() const {
  OptionErrors e = CheckFieldRanges(*this);
  e.Check(!(max_distance < base_distance), "max_distance", "must be >= base_distance");
  return e.Join();
}

std::string TrackManagementOptions::Validate() const {
  OptionErrors e = CheckFieldRanges(*this);
  e.Check(confirm_window >= confirm_hits, "confirm_window", "must be >= confirm_hits");
  return e.Join();
}

std::string MotionClassOptions::Validate() const {
  OptionErrors e = CheckFieldRanges(*this);
  e.Check(!(static_speed > moving_speed), "static_speed", "must be <= moving_speed");
  return e.Join();
}

struct TrackManager::Impl {
  struct Track {
    int id = -1;
    std::unique_ptr<ObjectTracker> tracker;
    TrackEstimate estimate;      ///< after the last Step
    double time = 0.0;           ///< track time of `estimate`
    // Shape relative to the reference point, vehicle-frame axes at `time`: rotated on with the
    // predicted yaw change rather than re-read from a (noisy, at low speed) heading.
    /// Points of the last hits in the (dead-reckoned) world frame, newest last: the shape the
    /// association gates against, moved on with the track's velocity over ground.
    struct Memory {
      double time = 0.0;
      std::vector<Vec2> world;
    };
    std::deque<Memory> memory;
    std::vector<Vec2> hull_world;  ///< estimate.hull at `time`, world frame
    int sweeps = 0, hits = 0, misses = 0;
    int last_hit_points = 0;           ///< points of the last update that had points
    double last_hit_time = 0.0;
    bool confirmed = false, moving = false, too_large = false;
    bool line_like = false;             ///< last points form a thin line (aperture rule)
    int beams = 0;                      ///< distinct beams (sensor, azimuth) in the last points
    /// World-frame centroid of the points of recent hits: the motion the points themselves show,
    /// independent of the tracker's estimate.
    std::deque<std::pair<double, Vec2>> centroids;
    Vec2 line_normal = Vec2::UnitY();   ///< across that line
    bool has_birth_world = false;
    Vec2 birth_world = Vec2::Zero();
    int moving_count = 0, static_count = 0;
    std::vector<int> point_indices;
    // Prediction to the sweep time, recomputed every Step.
    std::vector<Vec2> pred_shape, pred_hull;
    Box2 pred_box;
    double gate = 0.0;
  };

  TrackerFactory factory;
  GatingOptions gating;
  TrackManagementOptions management;
  MotionClassOptions motion;
  std::vector<SensorInfo> sensors;
  uint64_t seed = 0;
  std::vector<Track> tracks;
  int next_id = 0;
  bool has_odometry = false;
  double odometry_time = 0.0;
  Pose2 world_T_vehicle;  ///< dead-reckoned ego pose, only for displacement over ground
  std::vector<ManagedTrackView> views;

  /// Dead-reckoned ego pose at time `t` (within the current sweep's ego interval).
  Pose2 WorldTVehicleAt(double t, const EgoMotion& ego) const {
    return world_T_vehicle * CtrvDelta(ego.speed, ego.yaw_rate, t - odometry_time);
  }

  void PredictShape(Track& t, double sweep_time, const EgoMotion& ego) const {
    const double dt = sweep_time - t.time;
    const TrackEstimate& e = t.estimate;
    // Velocity over ground in world axes; constant-velocity extrapolation is plenty for a gate.
    // A track that has been static for min_static_updates hits keeps its shape in place: a
    // mean-point filter on a parked car passed at close range reports the sliding visible part
    // as speed, and a shape moved with it would reach the next parked car. (A starting car is
    // slow at first: its last hit's points still gate it until it is classified moving.)
    const bool settled_static = !t.moving && t.hits >= motion.min_static_updates;
    const Vec2 v_world = e.initialized && !settled_static ? Rotate(e.velocity, WorldTVehicleAt(t.time, ego).yaw)
                                                          : Vec2::Zero();
    const Pose2 vehicle_T_world = world_T_vehicle.Inverse();
    t.pred_shape.clear();
    t.pred_hull.clear();
    t.pred_box = Box2{};
    std::vector<Vec2> all;
    for (auto it = t.memory.rbegin(); it != t.memory.rend(); ++it)
      for (const Vec2& p : it->world) all.push_back(vehicle_T_world * (p + v_world * (sweep_time - it->time)));
    t.pred_shape = Thin(std::move(all), gating.max_shape_points);
    for (const Vec2& p : t.pred_shape) t.pred_box.Add(p);
    for (const Vec2& h : t.hull_world) {
      t.pred_hull.push_back(vehicle_T_world * (h + v_world * dt));
      t.pred_box.Add(t.pred_hull.back());
    }
    if (e.initialized) {
      const Eigen::Matrix2d pos = e.covariance.topLeftCorner<2, 2>();
      const double var = std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(pos).eigenvalues().maxCoeff());
      t.gate = gating.base_distance + gating.sigma_factor * std::sqrt(std::isfinite(var) ? var : 0.0);
    } else {
      t.gate = gating.base_distance + gating.tentative_max_speed * std::abs(dt);
    }
    if (t.hits > 0) t.gate += gating.coast_gate_rate * std::max(0.0, t.time - t.last_hit_time);
    t.gate = std::min(t.gate, gating.max_distance);
  }

  double PointDistance(const Track& t, const Vec2& p) const {
    double best = PolygonDistance(p, t.pred_hull);
    for (const Vec2& q : t.pred_shape) best = std::min(best, (q - p).norm());
    return best;
  }

  bool InsideFov(const Vec2& p_vehicle) const {
    if (sensors.empty()) return true;
    for (const SensorInfo& s : sensors) {
      const Vec2 p = s.vehicle_T_sensor.Inverse() * p_vehicle;
      const double az = std::atan2(p.y(), p.x());
      const bool in_azimuth = s.FullCircle() || (az >= s.min_azimuth + management.fov_margin &&
                                                 az <= s.max_azimuth - management.fov_margin);
      if (in_azimuth && p.norm() <= s.max_range + management.range_margin)
        return true;
    }
    return false;
  }

  // The stages of Step (defined below, in the order Step runs them). Point sets are indices
  // into the sweep's `points`.

  /// Dead-reckons world_T_vehicle to `sweep_time` (the first sweep starts the odometry).
  void AdvanceOdometry(double sweep_time, const EgoMotion& ego);
  /// Distance of each point of `idx` to the predicted shape of `t`; all infinite when the
  /// points' bounds `box` is farther than the gate from the predicted bounds (PredictShape).
  std::vector<double> Distances(const std::vector<ScanPoint>& points, const std::vector<int>& idx,
                                const Track& t, const Box2& box) const;
  /// The measurements: each segment, except that one which several initialized tracks each
  /// gate enough points of (split_min_points / split_min_fraction) is split among them by the
  /// nearest predicted shape. Needs PredictShape of this sweep.
  std::vector<std::vector<int>> SplitSharedSegments(const std::vector<ScanPoint>& points,
                                                    const std::vector<Segment>& segments) const;
  /// Cost (measurement x track): the mean gate-clipped point distance where at least
  /// min_inlier_fraction of the points are inside the track's gate, else infinity.
  Eigen::MatrixXd GatedCosts(const std::vector<ScanPoint>& points,
                             const std::vector<std::vector<int>>& measurements) const;
  /// Points per track: its assigned measurement and the leftover measurements whose cheapest
  /// gated track it is. Measurements no track gates become `births`.
  void Distribute(const std::vector<std::vector<int>>& measurements, const Eigen::MatrixXd& cost,
                  const AssignmentResult& assignment, std::vector<std::vector<int>>& track_points,
                  std::vector<std::vector<int>>& births) const;
  /// Merges births closer than birth_merge_distance (one object seen in pieces) and drops
  /// those with fewer than min_birth_points points.
  void MergeBirths(const std::vector<ScanPoint>& points, std::vector<std::vector<int>>& births) const;
  /// One sweep of track `t` with its points `idx` (none: a miss): tracker predict (not for a
  /// birth) and update, hit/miss counters, shape memory, hull, and the motion class.
  void UpdateTrack(Track& t, const std::vector<ScanPoint>& points, std::vector<int> idx, bool birth,
                   double sweep_time, const EgoMotion& ego);
  /// The evidence of a hit with points `pts` at track time `t_track`: shape memory, extent,
  /// line shape and beams, point centroids. Returns whether the points register onto the past
  /// points without motion (evidence against moving).
  bool RecordHit(Track& t, const std::vector<ScanPoint>& pts, double t_track, const Pose2& world_T_now,
                 const EgoMotion& ego) const;
  /// RecordHit's line shape: whether the hit's points (`shape`, track frame around the
  /// reference) form a thin line, and its normal (principal axes). Returns their mean.
  Vec2 RecordLineShape(Track& t, const std::vector<Vec2>& shape) const;
  /// RecordHit's registration evidence: the hit's points lie where the remembered points of
  /// ~motion_window ago were, rather than where the track's or the centroids' velocity moves them.
  bool RegistersStatic(const Track& t, const std::vector<Vec2>& shape, const Vec2& mean, double t_track,
                       const Pose2& world_T_now) const;
  /// Static vs moving from the motion over ground, after a hit of an initialized track.
  void ClassifyMotion(Track& t, const Pose2& world_T_now, bool registered_static) const;
  /// A new track (next id, tracker from the factory) for each birth, updated with its points.
  void StartTracks(const std::vector<ScanPoint>& points, std::vector<std::vector<int>> births,
                   double sweep_time, const EgoMotion& ego);
  /// Confirms tentative tracks with enough hits; drops failed tentative tracks, confirmed ones
  /// that coasted too long or were missed outside the field of view, and younger duplicates.
  void ConfirmAndDelete(double sweep_time);
  /// `views` from the tracks.
  void PublishViews();
};

TrackManager::TrackManager(TrackerFactory factory, const GatingOptions& gating,
                           const TrackManagementOptions& management,
                           const MotionClassOptions& motion, std::vector<SensorInfo> sensors,
                           uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (!factory) throw std::invalid_argument("TrackManager: empty tracker factory");
  OptionErrors problems;
  problems.Nest("gating", gating.Validate());
  problems.Nest("management", management.Validate());
  problems.Nest("motion", motion.Validate());
  ThrowIfInvalid("track manager options", problems.Join());
  impl_->factory = std::move(factory);
  impl_->gating = gating;
  impl_->management = management;
  impl_->motion = motion;
  impl_->sensors = std::move(sensors);
  impl_->seed = seed;
}

TrackManager::~TrackManager() = default;
TrackManager::TrackManager(TrackManager&&) noexcept = default;
TrackManager& TrackManager::operator=(TrackManager&&) noexcept = default;

const std::vector<ManagedTrackView>& TrackManager::tracks() const { return impl_->views; }
int TrackManager::num_ids() const { return impl_->next_id; }

// ---- The stages of Step, in order. ----

void TrackManager::Impl::AdvanceOdometry(double sweep_time, const EgoMotion& ego) {
  if (!has_odometry) {
    has_odometry = true;
    odometry_time = sweep_time;
  } else {
    world_T_vehicle = world_T_vehicle * CtrvDelta(ego.speed, ego.yaw_rate, sweep_time - odometry_time);
    odometry_time = sweep_time;
  }
}

std::vector<double> TrackManager::Impl::Distances(const std::vector<ScanPoint>& points,
                                                  const std::vector<int>& idx, const Track& t,
                                                  const Box2& box) const {
  std::vector<double> d(idx.size(), std::numeric_limits<double>::infinity());
  if (!box.Overlaps(t.pred_box, t.gate)) return d;
  for (std::size_t k = 0; k < idx.size(); ++k)
    d[k] = PointDistance(t, points[static_cast<std::size_t>(idx[k])].p_vehicle);
  return d;
}

std::vector<std::vector<int>> TrackManager::Impl::SplitSharedSegments(const std::vector<ScanPoint>& points,
                                                                      const std::vector<Segment>& segments) const {
  const int num_tracks = static_cast<int>(tracks.size());
  std::vector<std::vector<int>> measurements;
  for (const Segment& s : segments) {
    const Box2 box = Bounds(points, s.indices);
    std::vector<int> touching;
    std::vector<std::vector<double>> dist;
    if (gating.split_segments) {
      for (int ti = 0; ti < num_tracks; ++ti) {
        const Track& t = tracks[static_cast<std::size_t>(ti)];
        if (!t.estimate.initialized) continue;
        // The fraction is of the smaller of the segment and the track's last hit: a small far
        // car merged into the segment of a big near one (parked cars seen along the row) is
        // still a substantial part of its own track, and must not be handed to the near one.
        const double base = static_cast<double>(std::min<std::size_t>(
            s.indices.size(), static_cast<std::size_t>(std::max(1, t.last_hit_points))));
        const double need = std::max<double>(gating.split_min_points, gating.split_min_fraction * base);
        std::vector<double> d = Distances(points, s.indices, t, box);
        const auto in = std::count_if(d.begin(), d.end(), [&](double v) { return v <= t.gate; });
        if (static_cast<double>(in) >= need) {
          touching.push_back(ti);
          dist.push_back(std::move(d));
        }
      }
    }
    if (touching.size() < 2) {
      measurements.push_back(s.indices);
      continue;
    }
    std::vector<std::vector<int>> parts(touching.size());
    for (std::size_t k = 0; k < s.indices.size(); ++k) {
      std::size_t best = 0;
      for (std::size_t j = 1; j < touching.size(); ++j)
        if (dist[j][k] < dist[best][k]) best = j;
      parts[best].push_back(s.indices[k]);
    }
    for (auto& p : parts)
      if (!p.empty()) measurements.push_back(std::move(p));
  }
  return measurements;
}

Eigen::MatrixXd TrackManager::Impl::GatedCosts(const std::vector<ScanPoint>& points,
                                               const std::vector<std::vector<int>>& measurements) const {
  const int num_tracks = static_cast<int>(tracks.size());
  const int num_meas = static_cast<int>(measurements.size());
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(num_meas, num_tracks, std::numeric_limits<double>::infinity());
  for (int mi = 0; mi < num_meas; ++mi) {
    const std::vector<int>& idx = measurements[static_cast<std::size_t>(mi)];
    const Box2 box = Bounds(points, idx);
    for (int ti = 0; ti < num_tracks; ++ti) {
      const Track& t = tracks[static_cast<std::size_t>(ti)];
      const std::vector<double> d = Distances(points, idx, t, box);
      int in = 0;
      double sum = 0.0;
      for (double v : d) {
        if (v <= t.gate) ++in;
        sum += std::min(v, t.gate);
      }
      if (in > 0 && static_cast<double>(in) >= gating.min_inlier_fraction * static_cast<double>(idx.size()))
        cost(mi, ti) = sum / static_cast<double>(idx.size());
    }
  }
  return cost;
}

void TrackManager::Impl::Distribute(const std::vector<std::vector<int>>& measurements,
                                    const Eigen::MatrixXd& cost, const AssignmentResult& assignment,
                                    std::vector<std::vector<int>>& track_points,
                                    std::vector<std::vector<int>>& births) const {
  const int num_tracks = static_cast<int>(tracks.size());
  const int num_meas = static_cast<int>(measurements.size());
  track_points.assign(static_cast<std::size_t>(num_tracks), {});
  births.clear();
  for (int mi = 0; mi < num_meas; ++mi) {
    int ti = assignment.row_to_col[static_cast<std::size_t>(mi)];
    if (ti < 0) {
      double best = std::numeric_limits<double>::infinity();
      for (int tj = 0; tj < num_tracks; ++tj)
        if (cost(mi, tj) < best) {
          best = cost(mi, tj);
          ti = tj;
        }
    }
    const std::vector<int>& idx = measurements[static_cast<std::size_t>(mi)];
    if (ti >= 0) {
      auto& tp = track_points[static_cast<std::size_t>(ti)];
      tp.insert(tp.end(), idx.begin(), idx.end());
    } else {
      births.push_back(idx);
    }
  }
}

void TrackManager::Impl::MergeBirths(const std::vector<ScanPoint>& points,
                                     std::vector<std::vector<int>>& births) const {
  // Segments born in the same sweep this close together are one object seen in pieces (a
  // truck's cab and box, a car cut by an occluder at first sight): one birth.
  if (births.size() > 1 && management.birth_merge_distance > 0.0) {
    const double r = management.birth_merge_distance;
    std::vector<int> parent(births.size());
    for (std::size_t i = 0; i < births.size(); ++i) parent[i] = static_cast<int>(i);
    std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
    std::vector<Box2> boxes;
    for (const auto& b : births) boxes.push_back(Bounds(points, b));
    for (std::size_t i = 0; i < births.size(); ++i)
      for (std::size_t j = i + 1; j < births.size(); ++j) {
        if (!boxes[i].Overlaps(boxes[j], r)) continue;
        bool close = false;
        for (int a : births[i]) {
          for (int b : births[j])
            if ((points[static_cast<std::size_t>(a)].p_vehicle - points[static_cast<std::size_t>(b)].p_vehicle).norm() <= r) {
              close = true;
              break;
            }
          if (close) break;
        }
        if (close) parent[static_cast<std::size_t>(find(static_cast<int>(j)))] = find(static_cast<int>(i));
      }
    std::vector<std::vector<int>> merged(births.size());
    for (std::size_t i = 0; i < births.size(); ++i) {
      auto& dst = merged[static_cast<std::size_t>(find(static_cast<int>(i)))];
      dst.insert(dst.end(), births[i].begin(), births[i].end());
    }
    births.clear();
    for (auto& b : merged)
      if (!b.empty()) births.push_back(std::move(b));
  }
  births.erase(std::remove_if(births.begin(), births.end(),
                              [&](const std::vector<int>& b) {
                                return static_cast<int>(b.size()) < management.min_birth_points;
                              }),
               births.end());
}

void TrackManager::Impl::UpdateTrack(Track& t, const std::vector<ScanPoint>& points, std::vector<int> idx,
                                     bool birth, double sweep_time, const EgoMotion& ego) {
  bool registered_static = false;  // this sweep's points fit the past points without motion
  std::sort(idx.begin(), idx.end());
  std::vector<ScanPoint> pts;
  pts.reserve(idx.size());
  double tsum = 0.0;
  for (int i : idx) {
    pts.push_back(points[static_cast<std::size_t>(i)]);
    tsum += pts.back().time;
  }
  double t_track = pts.empty() ? sweep_time : tsum / static_cast<double>(pts.size());
  if (!birth) {
    t_track = std::max(t_track, t.time);
    t.tracker->Predict(t_track, ego);
  }
  t.tracker->Update(pts);
  t.estimate = t.tracker->Estimate();
  t.estimate.track = t.id;
  t.time = t_track;
  const Pose2 world_T_now = WorldTVehicleAt(t_track, ego);
  ++t.sweeps;
  t.point_indices = idx;
  if (!pts.empty()) {
    registered_static = RecordHit(t, pts, t_track, world_T_now, ego);
  } else {
    ++t.misses;
  }
  t.hull_world.clear();
  for (const Vec2& h : t.estimate.hull) t.hull_world.push_back(world_T_now * h);

  // Static vs moving, from the motion over ground.
  if (!pts.empty() && t.estimate.initialized) ClassifyMotion(t, world_T_now, registered_static);
}

bool TrackManager::Impl::RecordHit(Track& t, const std::vector<ScanPoint>& pts, double t_track,
                                   const Pose2& world_T_now, const EgoMotion& ego) const {
  ++t.hits;
  t.misses = 0;
  t.last_hit_points = static_cast<int>(pts.size());
  t.last_hit_time = t_track;
  std::vector<Vec2> shape;
  shape.reserve(pts.size());
  Box2 extent;
  for (const ScanPoint& p : pts) {
    const Vec2 q = CtrvDelta(ego.speed, ego.yaw_rate, p.time - t_track) * p.p_vehicle;
    shape.push_back(q - t.estimate.reference);
    extent.Add(q);
  }
  const Vec2 mean = RecordLineShape(t, shape);
  std::set<std::pair<int, long long>> beams;
  for (const ScanPoint& p : pts) beams.emplace(p.sensor, std::llround(p.azimuth * 1e5));
  t.beams = static_cast<int>(beams.size());
  t.centroids.emplace_back(t_track, world_T_now * (mean + t.estimate.reference));
  while (t.centroids.size() > 1 && t.centroids.front().first < t_track - motion.motion_window)
    t.centroids.pop_front();
  const bool registered_static = RegistersStatic(t, shape, mean, t_track, world_T_now);
  Track::Memory entry;
  entry.time = t_track;
  for (const Vec2& s : Thin(std::move(shape), gating.max_shape_points))
    entry.world.push_back(world_T_now * (s + t.estimate.reference));
  t.memory.push_back(std::move(entry));
  while (!t.memory.empty() && t.memory.front().time < t_track - gating.shape_memory_time) t.memory.pop_front();
  if ((extent.hi - extent.lo).norm() > motion.max_moving_extent) t.too_large = true;
  return registered_static;
}

Vec2 TrackManager::Impl::RecordLineShape(Track& t, const std::vector<Vec2>& shape) const {
  // Principal axes of the points, for the aperture rule.
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Vec2 mean = Vec2::Zero();
  for (const Vec2& s : shape) mean += s;
  mean /= static_cast<double>(shape.size());
  for (const Vec2& s : shape) cov += (s - mean) * (s - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> pca(cov);
  const Vec2 minor = pca.eigenvectors().col(0), major = pca.eigenvectors().col(1);
  double lo_minor = 1e300, hi_minor = -1e300, lo_major = 1e300, hi_major = -1e300;
  for (const Vec2& s : shape) {
    lo_minor = std::min(lo_minor, s.dot(minor));
    hi_minor = std::max(hi_minor, s.dot(minor));
    lo_major = std::min(lo_major, s.dot(major));
    hi_major = std::max(hi_major, s.dot(major));
  }
  t.line_like = hi_minor - lo_minor < motion.line_max_width && hi_major - lo_major > motion.line_min_length;
  t.line_normal = minor;
  return mean;
}

bool TrackManager::Impl::RegistersStatic(const Track& t, const std::vector<Vec2>& shape, const Vec2& mean,
                                         double t_track, const Pose2& world_T_now) const {
  // Registration evidence for the motion class: do this sweep's points lie where the points
  // of ~motion_window ago were (static), or where they were moved to with the track's (or
  // the points' centroid) velocity? A parked car passed at close range shows a sliding
  // visible part (its centroid and a mean-point filter "move") but its points stay put.
  if (!(!t.moving && t.estimate.initialized && std::abs(t.estimate.speed) >= motion.moving_speed &&
        !t.memory.empty()))
    return false;
  const Track::Memory* past = nullptr;
  for (const Track::Memory& e : t.memory)
    if (e.time >= t_track - motion.motion_window) {
      past = &e;
      break;
    }
  const double dt = past ? t_track - past->time : 0.0;
  if (!(past && !past->world.empty() && dt >= 0.5 * motion.motion_window)) return false;
  std::vector<Vec2> now_world;
  for (const Vec2& s : Thin(shape, motion.registration_points))
    now_world.push_back(world_T_now * (s + t.estimate.reference));
  auto misfit = [&](const Vec2& shift) {
    double sum = 0.0;
    for (const Vec2& p : now_world) {
      double best = motion.registration_clip;
      for (const Vec2& q : past->world) best = std::min(best, (q + shift - p).norm());
      sum += best;
    }
    return sum / static_cast<double>(now_world.size());
  };
  const Vec2 v_track = Rotate(t.estimate.velocity, world_T_now.yaw);
  Vec2 v_centroid = Vec2::Zero();
  const double span = t_track - t.centroids.front().first;
  if (span > 0.0) v_centroid = (world_T_now * (mean + t.estimate.reference) - t.centroids.front().second) / span;
  const double still = misfit(Vec2::Zero());
  const double moved = std::min(misfit(v_track * dt), misfit(v_centroid * dt));
  return still <= motion.registration_static_distance || !(moved < motion.registration_ratio * still);
}

void TrackManager::Impl::ClassifyMotion(Track& t, const Pose2& world_T_now, bool registered_static) const {
  const Vec2 world = world_T_now * t.estimate.reference;
  if (!t.has_birth_world) {
    t.has_birth_world = true;
    t.birth_world = world;
  }
  const double speed = std::abs(t.estimate.speed);
  const double moved = (world - t.birth_world).norm();
  if (!t.moving) {
    // Too few beams say nothing about the motion (a lone return sliding along a wall):
    // such an update neither counts for nor against moving.
    // The points must move too: the centroid of the points over the last motion_window,
    // over ground (a diverged tracker can report any speed). Aperture rule on that motion.
    const double span = t.centroids.back().first - t.centroids.front().first;
    const bool informative = t.beams >= motion.min_beams && span >= 0.5 * motion.motion_window;
    Vec2 v_points = Vec2::Zero();
    if (span > 0.0) v_points = (t.centroids.back().second - t.centroids.front().second) / span;
    const Vec2 normal_world = Rotate(t.line_normal, world_T_now.yaw);
    const bool observable = !t.line_like || std::abs(v_points.dot(normal_world)) >= motion.moving_speed;
    const bool fast = speed >= motion.moving_speed && v_points.norm() >= motion.moving_speed &&
                      moved >= motion.min_displacement && !t.too_large && observable &&
                      !registered_static;
    if (informative) t.moving_count = fast ? t.moving_count + 1 : 0;
    if (t.moving_count >= motion.min_moving_updates) {
      t.moving = true;
      t.static_count = 0;
    }
  } else {
    t.static_count = speed < motion.static_speed ? t.static_count + 1 : 0;
    if (t.static_count >= motion.min_static_updates || t.too_large) {
      t.moving = false;
      t.moving_count = 0;
    }
  }
}

void TrackManager::Impl::StartTracks(const std::vector<ScanPoint>& points, std::vector<std::vector<int>> births,
                                     double sweep_time, const EgoMotion& ego) {
  for (std::vector<int>& idx : births) {
    Track t;
    t.id = next_id++;
    t.tracker = factory(t.id, DeriveSeed(seed, "track", static_cast<uint64_t>(t.id)));
    if (!t.tracker) throw std::runtime_error("TrackManager: the tracker factory returned null");
    t.time = sweep_time;
    UpdateTrack(t, points, std::move(idx), true, sweep_time, ego);
    tracks.push_back(std::move(t));
  }
}

void TrackManager::Impl::ConfirmAndDelete(double sweep_time) {
  std::vector<Track> kept;
  kept.reserve(tracks.size());
  for (Track& t : tracks) {
    bool drop = false;
    if (!t.confirmed) {
      if (t.hits >= management.confirm_hits && t.estimate.initialized) {
        t.confirmed = true;
      } else if (t.misses >= management.tentative_max_misses ||
                 (t.sweeps >= management.confirm_window && t.hits < management.confirm_hits) ||
                 t.sweeps >= management.confirm_window + management.max_init_sweeps) {
        drop = true;
      }
    }
    if (t.confirmed) {
      if (sweep_time - t.last_hit_time > management.max_coast_time) drop = true;
      if (t.misses > 0 && !InsideFov(t.estimate.reference)) drop = true;
    }
    if (!drop) {
      // Older tracks come first (id order): a younger one sitting on an older one is a duplicate.
      for (const Track& older : kept) {
        // A younger confirmed static track inside an older moving one's hull is another object
        // (a parked car the moving one passes closely, whose hull grew over it), not a
        // duplicate. (A younger moving track on an older static one is one: a parked car that
        // starts and got a second track.)
        if (t.confirmed && older.confirmed && !t.moving && older.moving) continue;
        const bool inside = PolygonDistance(t.estimate.reference, older.estimate.hull) == 0.0;
        if (inside || (t.estimate.reference - older.estimate.reference).norm() < management.duplicate_distance) {
          drop = true;
          break;
        }
      }
    }
    if (!drop) kept.push_back(std::move(t));
  }
  tracks = std::move(kept);
}

void TrackManager::Impl::PublishViews() {
  views.clear();
  for (const Track& t : tracks) {
    ManagedTrackView v;
    v.id = t.id;
    v.confirmed = t.confirmed;
    v.moving = t.moving;
    v.updated = t.misses == 0;
    v.estimate = t.estimate;
    v.point_indices = t.point_indices;
    views.push_back(std::move(v));
  }
}

std::vector<ManagedTrackView> TrackManager::Step(const std::vector<ScanPoint>& points,
                                                 const std::vector<Segment>& segments,
                                                 double sweep_time, const EgoMotion& ego) {
  Impl& m = *impl_;
  m.AdvanceOdometry(sweep_time, ego);
  // 1. Predicted shapes and gates.
  for (Impl::Track& t : m.tracks) m.PredictShape(t, sweep_time, ego);
  const int num_tracks = static_cast<int>(m.tracks.size());
  // 2. Split segments that several initialized tracks share, by the nearest predicted shape.
  const std::vector<std::vector<int>> measurements = m.SplitSharedSegments(points, segments);
  // 3. Gated costs and the GNN assignment (Hungarian).
  const Eigen::MatrixXd cost = m.GatedCosts(points, measurements);
  const AssignmentResult assignment = SolveAssignment(cost);
  // 4. Leftover measurements join their best gated track; the rest are births.
  std::vector<std::vector<int>> track_points, births;
  m.Distribute(measurements, cost, assignment, track_points, births);
  m.MergeBirths(points, births);
  // 5. Update the existing tracks, then start the new ones.
  for (int ti = 0; ti < num_tracks; ++ti)
    m.UpdateTrack(m.tracks[static_cast<std::size_t>(ti)], points,
                  std::move(track_points[static_cast<std::size_t>(ti)]), false, sweep_time, ego);
  m.StartTracks(points, std::move(births), sweep_time, ego);
  // 6. Confirmation and deletion.
  m.ConfirmAndDelete(sweep_time);
  m.PublishViews();
  return m.views;
}

}  // namespace shapetrack::tracker
