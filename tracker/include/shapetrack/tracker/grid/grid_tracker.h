// The paper's tracker: a grid-based Rao-Blackwellized particle filter (Schuetz et al. 2013).
//
// Each particle q = (X, S) (Eq. 22) carries the CTRV state X = [x, y, Psi, v, omega] of a fixed
// anchor point on the object (Eq. 1) and the shape S = (M, C): an object-local log-odds
// occupancy grid M fixed to the anchor and rotated by Psi (Eq. 13-17) and the offset C from the
// anchor to the center of gravity (Eq. 14, 24). One update predicts every particle (CTRV on the
// center of gravity, Eq. 2-12, then ego compensation), weighs it against its map before the scan
// is inserted (Eq. 18-21, 23), resamples (systematic SIR) when the effective sample size is low,
// inserts the scan into each particle's map and updates the offset (Eq. 24).
//
// Speed: maps are stored as 16x16 tiles of int16 log-odds; tiles are reference counted and
// copied on write, so resampling copies pointers (see occupancy_grid.h). Particles are processed
// in parallel on `num_threads` threads with results byte-identical to one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/common/geometry.h"
#include "shapetrack/tracker/core/object_tracker.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::tracker {

class OptionVisitor;  // option_fields.h

/// Every parameter of the grid tracker. The defaults are the measured model of docs/accuracy.md
/// (issue 12): one shared map per track that counts hits and traces free space, weighed by
/// normalized O(z) with the field of view modeled, a pivot near the rear axle and a windowed
/// initialization. The preset `paper` (option_fields.cc, PaperSettings) restores the paper's
/// literal model: a map per particle (Eq. 22), alpha = 0.03, 100 particles, the two-step
/// initialization, CTRV at the centre of gravity.
struct GridTrackerOptions {
  // --- particle filter (Sec. IV-D, Eq. 22-23) ---
  int num_particles = 300;          ///< particles per track (paper: 100)
  double resample_threshold = 0.5;  ///< resample when ESS < threshold * num_particles (0..1]
  /// false: every particle carries its own map (the paper's Rao-Blackwellization, Eq. 22);
  /// true: one map per track, weighed by every particle and updated once per scan at the
  /// weighted-mean pose (docs/tracker.md).
  bool shared_map = true;
  // --- shape grid (Sec. IV-B1, Eq. 13-17) ---
  double cell_size = 0.2;           ///< m, grid cell edge length
  double max_grid_extent = 40.0;    ///< m; hits farther than this from the anchor are dropped
  double hit_probability = 0.7;     ///< inverse sensor model P(m|z) at the cell nearest a hit
  double log_odds_min = -2.0;       ///< clamp of the cell log-odds (no free space: unused below 0)
  double log_odds_max = 6.0;        ///< clamp of the cell log-odds (Eq. 17)
  // --- measurement uncertainty: the ellipse of Fig. 4 ---
  double range_sigma = 0.1;         ///< m, 1-sigma range noise (LD-MRS)
  double bearing_sigma = 0.0007;    ///< rad, 1-sigma bearing noise (the LD-MRS's 0.04 deg jitter)
  double kernel_sigmas = 2.0;       ///< a hit covers the cells within this Mahalanobis radius
  /// Mahalanobis radius of the cells a hit adds evidence to (Eq. 17); kernel_sigmas is then only
  /// the radius over which it is weighed (Eq. 21). 0 = only the cell nearest the hit: the map
  /// counts hits, and the noise is accounted for once, when weighing. Used with shared_map;
  /// per-particle maps insert with the kernel they weigh with (the paper's one ellipse).
  double insert_sigmas = 0.0;
  /// How the rays of one scan update a cell (Eq. 17). false: every ray adds its evidence (the
  /// paper's update per measurement; with free space, each ray also adds a miss to every cell
  /// it crossed). true: each cell takes at most one update per scan, a hit before a miss
  /// (cartographer's probability grids), so the evidence of a scan does not grow with the
  /// number of layers and beams that reach one cell. Used with shared_map (per-particle maps
  /// update per ray).
  bool per_scan_updates = false;
  // --- negative evidence along the ray (the paper's future work, Sec. IV-C; off = the paper) ---
  bool free_space = true;           ///< cells a ray crossed before its hit become more free
  double free_probability = 0.35;   ///< inverse sensor model P(m | z) of a crossed cell, (0, 0.5)
  double free_margin = 0.1;         ///< m before the hit that get no free space (range noise)
  double free_length = 1.0;         ///< m of ray before the margin that get free space
  /// What a shared map's particles are weighed against in O(z) (Eq. 21):
  ///  kOccupancy: P(m) of the map, with its free space (the paper's Eq. 21);
  ///  kHits: P(m) of the hits alone (the free space shapes only the extracted shapes);
  ///  kHitCounts: log(1 + n) / log(1 + n_max) of the number n of hits each cell took: a density
  ///    of the surface that never saturates, so O(z) peaks on a surface instead of being flat over
  ///    its noise band (a saturated band, or one whose sensor side free space cleared, lets the
  ///    pose slide; measured in docs/accuracy.md). Per-particle maps always use kOccupancy.
  enum class LikelihoodMap { kOccupancy, kHits, kHitCounts };
  LikelihoodMap likelihood_map = LikelihoodMap::kHits;
  // --- likelihood (Eq. 18-21) ---
  double alpha = 1.0;               ///< p(z|X,S) = exp(alpha * O(z)) (Eq. 19)
  /// Divide each hit's kernel weights by their sum, so O(z) of Eq. (21) is the map's occupancy
  /// around z in [0, 1] whatever the cell size and range (alpha is then per point).
  bool normalize_likelihood = true;
  /// Scans with more hits than this weigh as this many (alpha * this / n per hit): the hits of
  /// one scan are not independent (Eq. 18 assumes they are). 0 = every hit counts fully.
  int max_likelihood_points = 30;
  /// m; > 0: each hit weighs 1/n, n = the hits of the scan in its square of this size (vehicle
  /// frame), so every patch of surface counts once whatever its point density: the few returns
  /// on a car's front or back, which fix its position along the road, are not outvoted by the
  /// hundreds on its side, which do not (max_likelihood_points then caps the number of
  /// patches). 0 = every hit counts once.
  double likelihood_cell = 0.0;
  /// m; > 0 weighs each hit also by the cells its ray crossed just before it (from pass_margin
  /// back over pass_length), with total weight -pass_weight: a hit whose ray went through
  /// occupied cells is unlikely (the ray's free space in the measurement model, a discrete beam
  /// model). Without it O(z) is flat inside an occupied band and the estimate can slide into it.
  double pass_length = 0.0;
  double pass_margin = 0.1;         ///< m before the hit that the ray's check leaves out
  double pass_weight = 0.5;         ///< total weight of the crossed cells (hit kernel: 1 normalized)
  /// shared_map: the field of view in the likelihood, where the object leaves it. When a
  /// scanner's returns on the object reach its FOV border on one side (within
  /// fov_border_margin), the map's extent on the other side is its real end: a particle whose
  /// map reaches further there (in azimuth, past the returns' last one) contradicts that no
  /// return came from there, and loses fov_extent_weight per scanner angular step (fov_step)
  /// beyond fov_extent_tolerance. Without it only points off the map are penalized, not map
  /// without points, so the pose slides along a cut object (the leaving phase of Fig. 8).
  /// 0 = off (the paper: "the borders of the field of view are not modeled").
  double fov_extent_weight = 1.0;
  double fov_border_margin = 0.01;  ///< rad
  double fov_extent_tolerance = 0.005;  ///< rad
  double fov_step = 0.0043633;      ///< rad, the scanner's angular step (LD-MRS: 0.25 deg)
  /// shared_map: a scan-matched proposal (as the improved proposal of grid SLAM, Grisetti et
  /// al. 2007, and the sensor-based samples of Mixture-MCL, Thrun et al. 2001). Each scan the
  /// highest-weight particle's pose is shifted along and across its heading (steps of half a
  /// cell, up to shift_max); if a shift raises its log-likelihood by shift_gain or more, this
  /// fraction of the particles (the lowest-weight ones) is replaced by shifted copies, their
  /// speed spread by |shift| / 0.25 s. Without it a braking car seen from behind runs out of
  /// the cloud: the likelihood points 0.5 m back, but no particle is there (cut-in,
  /// docs/accuracy.md). 0 = off (the paper: samples from the motion model only).
  double shift_fraction = 0.1;
  double shift_max = 1.0;           ///< m
  double shift_gain = 2.0;          ///< log-likelihood gain that triggers the shifted copies
  // --- offset C (Sec. IV-B2, Eq. 24) ---
  int offset_window = 10;           ///< L, moving-average length of the offset
  double offset_threshold = 0.8;    ///< cells with P(m) above this span the offset's bounding box
  // --- abstract shape (Sec. V) ---
  double hull_threshold = 0.8;      ///< convex hull / box of cells with P(m) above this
  // --- process noise of the CTRV model (Sec. IV-A) ---
  double accel_sigma = 2.0;         ///< m/s^2, white acceleration noise
  /// m/s^3; > 0 gives every particle an acceleration that random-walks with this jerk (a
  /// constant-acceleration extension of the CTRV model, Eq. 3-12: a car pulling out or braking
  /// is not lagged by a constant-speed model); 0 = CTRV as in the paper.
  double jerk_sigma = 3.0;
  double yaw_accel_sigma = 2.0;     ///< rad/s^2, white yaw acceleration noise
  /// m/s^3; > 0 caps the yaw acceleration noise at lateral_jerk_sigma / v, so a fast car cannot
  /// swerve faster than a slow one (0 = the constant yaw_accel_sigma).
  double lateral_jerk_sigma = 0.0;
  /// Where the CTRV motion (Eq. 2-12) is applied: 0 = the centre of gravity (the paper); > 0 =
  /// on the object's long axis, this fraction of its length behind the front of the occupied box
  /// (a car or bus turns without slip about its rear axle, about 0.75 of its length behind the
  /// front). The length is at least pivot_min_length: a partial view (only the front face of an
  /// oncoming car) does not put the pivot on the front.
  double pivot_fraction = 0.75;
  double pivot_min_length = 4.5;    ///< m
  /// m; an object at least this wide (a bus or truck face) has at least pivot_long_length as its
  /// length for the pivot instead (0 = off): seen front-on, a 2.5 m wide bus turns about a point
  /// about 9 m behind its front, a 1.8 m wide car about 3.5 m.
  double pivot_long_width = 2.3;
  double pivot_long_length = 12.0;  ///< m
  // --- two-step initialization (Sec. V): Gaussian prior around the anchor, v0, Psi0 ---
  double init_position_sigma = 0.1; ///< m, spread of the anchor around the mean point
  double init_yaw_sigma = 0.3;      ///< rad, spread of Psi around Psi0
  double init_speed_sigma = 1.5;    ///< m/s, spread of v around v0
  double init_yaw_rate_sigma = 0.2; ///< rad/s, spread of omega around 0
  double min_init_dt = 1e-3;        ///< s; a second scan closer in time re-does the first step
  /// s; 0 = the paper's two-step initialization (two consecutive scans). > 0: the scans of this
  /// long a window are kept, v0 and Psi0 come from a straight-line fit of their mean points, and
  /// they are inserted into the map at the fitted poses (delayed insertion).
  double init_window = 0.3;
  /// m/s; with init_window > 0, a fitted speed below this takes Psi0 from the points' rectangle
  /// (the long axis of an L-shape fit) instead of the motion direction.
  double init_min_speed = 1.0;
  /// s; > 0: while a slow object's heading is open between its rectangle's four sides, the
  /// course of its mean points over this window decides it once that course is faster than
  /// init_min_speed (the side closest to the course keeps the particles): a parked car pulling
  /// out moves its points along its heading long before its scans alone tell the particles'
  /// sides apart (docs/accuracy.md). 0 = only the particle weights decide.
  double course_window = 0.5;
  /// s; a Predict further ahead than this drops the track state and starts the two-step
  /// initialization again (predicting a car seconds ahead at its old speed helps nobody).
  double max_gap = 3.0;
  /// s; a Predict up to this much earlier than the track time (overlapping sweeps of two
  /// scanners) keeps the state as it is; earlier than that is an error.
  double time_tolerance = 0.1;
  // --- speed (issue 7) ---
  int num_threads = 1;              ///< threads for the particles; 0 = all cores
  bool share_maps = true;           ///< copy-on-write tiles; false = deep copies (baseline)

  /// Empty if valid, else "field: message; field: message".
  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

class GridTrackerImpl;

class GridTracker : public ObjectTracker {
 public:
  /// Throws std::invalid_argument if options.Validate() is not empty. `seed` fully determines
  /// every random draw (per-particle streams), whatever options.num_threads.
  GridTracker(const GridTrackerOptions& options, uint64_t seed, int track_id);
  /// `sensors`: the scanners' mount poses (SensorInfo::id = ScanPoint::sensor), for the ray of
  /// each hit (its ellipse's direction, its free space). Points of unlisted sensors are taken
  /// as seen from the vehicle origin.
  GridTracker(const GridTrackerOptions& options, uint64_t seed, int track_id,
              const std::vector<SensorInfo>& sensors);
  ~GridTracker() override;
  GridTracker(GridTracker&&) noexcept;
  GridTracker& operator=(GridTracker&&) noexcept;

  std::string Name() const override { return "grid"; }
  /// Throws std::invalid_argument if t is not finite or more than time_tolerance earlier than
  /// the track time (state unchanged).
  void Predict(double t, const EgoMotion& ego) override;
  void Update(const std::vector<ScanPoint>& points) override;
  bool IsInitialized() const override;
  TrackEstimate Estimate() const override;

  const GridTrackerOptions& options() const;
  /// Bytes held by this track: particles plus every distinct map tile (shared tiles once).
  std::size_t MemoryBytes() const;
  /// Distinct map tiles currently referenced by the particles.
  std::size_t DistinctTiles() const;
  /// Number of resampling steps so far.
  int ResampleCount() const;
  /// Bytes of map state the last update had to read at least once (shared_map: the map's tile
  /// table, 2 B per cell, and the dense weigh window built from it, 4 B per cell; per-particle
  /// maps: every distinct tile the particles' maps reference, read and written). A lower bound
  /// of the map traffic, for comparing the update with the machine's memory bandwidth.
  std::size_t MapBytesTouched() const;

 private:
  std::unique_ptr<GridTrackerImpl> impl_;
};

}  // namespace shapetrack::tracker
