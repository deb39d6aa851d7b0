#pragma once
/// \file A loosely coupled, IMU-driven error-state EKF (MSF-style) for delayed poses.
///
/// State: position p_w, velocity v_w, orientation q_w_b of the IMU (body) frame, gyro
/// bias b_g and accelerometer bias b_a. The IMU propagates the state at its rate; an
/// absolute pose measurement stamped at its capture time t_m is applied on the state
/// buffered at t_m, and the IMU samples (and later measurements) after t_m are replayed
/// up to now. Error state (15): dp, dv, dtheta (right perturbation, q = q_hat Exp(dtheta)),
/// db_g, db_a. World z is up; gravity is (0, 0, -g).
#include <deque>
#include <vector>

#include <string_view>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/imu_noise.hpp"

namespace clb::estimation {

using Mat15 = Eigen::Matrix<double, 15, 15>;

/// The filter's parameters; every field but `imu` is configured (visit() documents them).
/// The meaning of the field `fusion` in the parameters of each loosely coupled estimator.
inline constexpr std::string_view kFusionFieldDoc =
    "MSF-style fusion filter of the estimator's poses with the IMU";

struct FusionParams {
  /// not configured here: an episode sets the experiment's IMU part and gravity
  /// (FusedPoseEstimator, imuNoiseOf), so filter and sensor always agree
  ImuNoise imu;
  double pose_sigma_p = 0.005;
  double pose_sigma_q = 0.005;
  double initial_sigma_p = 1e-3;
  double initial_sigma_v = 1e-2;
  double initial_sigma_q = 1e-3;
  double initial_sigma_bg = 1e-3;
  double initial_sigma_ba = 5e-2;
  double history_s = 2.0;
  bool delay_compensation = true;

  void visit(config::Visitor& v);
};

/// The filter's nominal state at one time.
struct FusionState {
  TimeNs t_ns = 0;
  Vec3 p_w = Vec3::Zero();
  Vec3 v_w = Vec3::Zero();
  Quat q_w_b = Quat::Identity();
  Vec3 b_g = Vec3::Zero();
  Vec3 b_a = Vec3::Zero();
  Mat15 P = Mat15::Identity();
  SE3 T_w_b() const { return makeSE3(q_w_b, p_w); }
};

/// What became of a pose measurement.
enum class MeasurementOutcome {
  kApplied,
  kTooOld,   ///< stamped before the kept history; ignored
  kPending,  ///< stamped after the latest IMU sample; applied once the IMU reaches it
};

class FusionFilter {
 public:
  explicit FusionFilter(const FusionParams& params);

  /// Starts the filter at `t_ns` with a known pose and velocity, the gyro bias `b_g`
  /// (rad/s) and a zero accelerometer bias; the initial_sigma_* give their uncertainty.
  void initialize(TimeNs t_ns, const SE3& T_w_b, const Vec3& v_w, const Vec3& b_g = Vec3::Zero());
  bool initialized() const { return !history_.empty(); }

  /// One IMU sample: the mean angular rate (rad/s) and specific force (m/s^2) in the body
  /// frame over (previous sample, t_ns]. `t_ns` must increase.
  void addImu(TimeNs t_ns, const Vec3& gyro, const Vec3& accel);

  /// An absolute pose of the body frame stamped at its capture time `t_ns` (at or before
  /// the latest IMU sample). Applied on the buffered state, then replayed to now; with
  /// `delay_compensation` off, applied at the latest IMU sample instead. Its noise is
  /// diag(pose_sigma_p^2, pose_sigma_q^2).
  MeasurementOutcome addPose(TimeNs t_ns, const SE3& T_w_b);

  /// The estimate's world frame moved (a loop closure): every buffered state and
  /// measurement becomes T_new_old times itself (position, velocity and attitude turned
  /// and shifted, the position and velocity covariance turned with them; the body-frame
  /// quantities, biases and the IMU samples, stay as they are).
  void applyWorldCorrection(const SE3& T_new_old);

  /// The state at the latest IMU sample.
  const FusionState& state() const;
  /// The pose at `t_ns` >= latest sample, extrapolated with the latest IMU reading.
  FusionState predict(TimeNs t_ns) const;
  /// The state at a past or present `t_ns` (within the kept history): the buffered state
  /// before it propagated with the IMU sample that spans it; at or after the latest sample
  /// this is predict(t_ns); before the kept history, the oldest kept state.
  FusionState stateAt(TimeNs t_ns) const;

 private:
  enum class Kind { kImu, kPose };
  struct Event {
    TimeNs t_ns;
    Kind kind;
    Vec3 gyro, accel;  // IMU reading
    SE3 T_w_b;         // pose measurement
  };
  void propagate(FusionState& s, TimeNs t_ns, const Vec3& gyro, const Vec3& accel) const;
  void update(FusionState& s, const SE3& T_w_b) const;
  /// The EKF update of a measurement on state s.
  template <int N>
  void applyUpdate(FusionState& s, const Eigen::Matrix<double, N, 1>& r,
                   const Eigen::Matrix<double, N, 15>& H,
                   const Eigen::Matrix<double, N, N>& Rm) const;
  void trimHistory();
  MeasurementOutcome addMeasurement(const Event& e);
  MeasurementOutcome insertMeasurement(const Event& e);

  FusionParams params_;
  // history_[i] is the state after events_[i]; history_[0] the initial state (no event)
  std::deque<FusionState> history_;
  std::deque<Event> events_;
  std::deque<Event> pending_;  // measurements stamped ahead of the IMU, by time
  Vec3 last_gyro_ = Vec3::Zero();
  Vec3 last_accel_ = Vec3::Zero();
};

}  // namespace clb::estimation
