// The paper's baseline (Sec. VI-B): a Kalman filter whose measurement is the mean point of the
// associated reflections. Two motion models: constant velocity (linear KF, state
// [x, y, vx, vy]) and CTRV (EKF, state [x, y, Psi, v, omega], Eq. 3-12 with the mean point as the
// reference). Same interface and outputs as the grid tracker; its shape is the convex hull of the
// current points. It suffers from the apparent motion of Fig. 2, which is the point of comparing.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "shapetrack/tracker/core/estimate.h"
#include "shapetrack/tracker/core/object_tracker.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::tracker {

class OptionVisitor;  // option_fields.h

struct KalmanOptions {
  double measurement_sigma = 0.3;   ///< m, 1-sigma noise of the mean point per axis
  double accel_sigma = 2.0;         ///< m/s^2, white acceleration noise (both models)
  double yaw_accel_sigma = 1.0;     ///< rad/s^2, white yaw acceleration noise (CTRV)
  double init_speed_sigma = 2.0;    ///< m/s, initial 1-sigma of the speed after the 2nd scan
  double init_yaw_sigma = 0.3;      ///< rad, initial 1-sigma of the yaw (CTRV)
  double init_yaw_rate_sigma = 0.3; ///< rad/s, initial 1-sigma of the yaw rate (CTRV)
  double min_init_dt = 1e-3;        ///< s; a second scan closer in time re-does the first step
  double max_gap = 3.0;             ///< s; a longer Predict restarts the two-step initialization
  double time_tolerance = 0.1;      ///< s; Predict this much into the past keeps the state, more throws

  /// Empty if valid, else "field: message; field: message".
  [[nodiscard]] std::string Validate() const;
  void VisitFields(OptionVisitor& v);  ///< lists every field once (option_fields.h)
};

class MeanPointKalman : public ObjectTracker {
 public:
  enum class Model { kConstantVelocity, kCtrv };

  /// Throws std::invalid_argument if options.Validate() is not empty.
  MeanPointKalman(Model model, const KalmanOptions& options, int track_id);

  /// "kf" for the constant-velocity KF, "ekf" for the CTRV EKF.
  std::string Name() const override;
  /// Throws std::invalid_argument if t is not finite or more than time_tolerance earlier than
  /// the track time (state unchanged).
  void Predict(double t, const EgoMotion& ego) override;
  void Update(const std::vector<ScanPoint>& points) override;
  bool IsInitialized() const override { return stage_ >= 2; }
  TrackEstimate Estimate() const override;

  Model model() const { return model_; }
  /// Internal state: [x, y, vx, vy] (CV, 4 used) or [x, y, Psi, v, omega] (CTRV), vehicle frame.
  const Eigen::Matrix<double, 5, 1>& state() const { return x_; }
  const Eigen::Matrix<double, 5, 5>& state_covariance() const { return P_; }

 private:
  int Dim() const { return model_ == Model::kConstantVelocity ? 4 : 5; }
  void PredictOverGround(double dt);
  void CompensateEgo(const EgoMotion& ego, double dt);

  Model model_;
  KalmanOptions options_;
  int track_id_;
  int stage_ = 0;  ///< 0: nothing yet, 1: first mean point seen, 2: initialized
  bool has_time_ = false;
  double time_ = 0.0;
  double first_time_ = 0.0;  ///< time of the first initialization step
  EgoMotion last_ego_;
  Eigen::Matrix<double, 5, 1> x_ = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix<double, 5, 5> P_ = Eigen::Matrix<double, 5, 5>::Zero();
  std::vector<Vec2> last_points_;  ///< current points, ego-compensated to time_
  int num_points_ = 0;             ///< points of the last update
};

}  // namespace shapetrack::tracker
