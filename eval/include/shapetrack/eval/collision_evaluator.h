// The pre-crash evaluation of one run (docs/outputs.md, "Collision warnings"): the runner hands
// it every scored estimate and ends each sweep; it runs the collision predictor (collision.h) on
// each estimate, on the truth and on the true future, keeps one timeline per (tracker, target),
// and yields the warn_* metrics and warnings.csv.
//
// Per sweep and target present (at the sweep's middle, or with an estimate of any tracker):
//   - the tracker's warning: its reported outline along its estimated CTRV motion in the vehicle
//     frame of the estimate's time, against the ego's outline along the ego motion of the sweep
//     (speed, yaw rate: what the trackers receive); no estimate = no warning;
//   - sweeps: the grid tracker's hull at each CollisionOptions::hull_thresholds value (from the
//     estimate's grid) and the box tracker's box grown by each box_margins value;
//   - the reference warning: the same predictor on the true outline, pose, speed and yaw rate of
//     the object and of the ego, at the same time;
//   - the actual collision: the true outlines overlap within [t, t + horizon] (closed-form truth,
//     sampled every actual_step, computed once per target over the run).
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "shapetrack/eval/collision.h"
#include "shapetrack/eval/metrics.h"
#include "shapetrack/eval/warnings.h"
#include "shapetrack/sim/simulation.h"
#include "shapetrack/tracker/core/estimate.h"

namespace shapetrack::eval {

class CollisionEvaluator {
 public:
  /// `trackers` and `targets` in the runner's order (indices k and o below). Keeps a reference to
  /// `sim`. Throws std::invalid_argument if options.Validate() is not empty or a target is unknown.
  CollisionEvaluator(const sim::Simulation& sim, std::vector<std::string> trackers,
                     std::vector<std::string> targets, const CollisionOptions& options);

  /// An initialized estimate of tracker k for target o in the current sweep (the last one wins).
  void AddEstimate(std::size_t k, std::size_t o, const tracker::TrackEstimate& estimate);
  /// Ends the sweep: one sample per tracker for every target present.
  void EndFrame(const sim::SimFrame& frame);

  /// WarningMetrics of (k, o) and, for the grid / box tracker, the sweep metrics.
  void AddMetrics(std::size_t k, std::size_t o, MetricMap* metrics) const;
  const std::vector<WarningSample>& Samples(std::size_t k, std::size_t o) const;
  /// warnings.csv: rows in sweep order, then tracker, then target.
  const std::string& WarningsCsv() const { return csv_; }
  /// Writes DIR/warnings.csv atomically (nothing if disabled).
  void Write(const std::string& dir) const;

 private:
  struct Pair {
    std::optional<tracker::TrackEstimate> pending;
    std::vector<WarningSample> samples;
    std::vector<std::vector<Contact>> sweep;  // [sweep value][sample]
  };
  Contact Reference(std::size_t o, double t) const;
  void Evaluate(std::size_t k, const tracker::TrackEstimate& est, const tracker::EgoMotion& ego,
                WarningSample* s, Pair* pair) const;
  std::vector<std::string> SweepSuffixes(std::size_t k) const;

  const sim::Simulation& sim_;
  std::vector<std::string> trackers_, targets_;
  CollisionOptions options_;
  double scan_period_ = 0.0;
  tracker::Polygon ego_outline_;
  std::vector<tracker::Polygon> target_outlines_;
  std::vector<std::vector<ContactInterval>> actual_;  // per target, over the whole run
  std::vector<std::vector<Pair>> pairs_;               // [tracker][target]
  std::string csv_;
};

/// The true gap between the outlines of the ego and `object` over [t0, t1], sampled every `dt`
/// while the object is present: its minimum (0 = overlap), when, and the first sampled instant
/// of overlap (NaN if none). For checking a scenario's geometry.
struct TrueGap {
  double min_gap = std::numeric_limits<double>::infinity();
  double time = std::numeric_limits<double>::quiet_NaN();
  double first_overlap = std::numeric_limits<double>::quiet_NaN();
};
TrueGap TrueMinimumGap(const sim::Simulation& sim, const std::string& object, double t0, double t1,
                       double dt);

}  // namespace shapetrack::eval
