#pragma once
/// \file The multi-state constraint Kalman filter of the `msckf` estimator: our own
/// implementation after Mourikis & Roumeliotis (ICRA 2007) with stereo observations as in
/// Sun et al. (RA-L 2018), first-estimate Jacobians after Li & Mourikis (IJRR 2013).
///
/// State: the IMU (orientation R_w_i, position p_w, velocity v_w, gyro bias b_g, accel
/// bias b_a) and a sliding window of clones (IMU poses at frame captures). Error state
/// (15 + 6 per clone): IMU (dtheta, dp, dv, db_g, db_a), then (dtheta, dp) per clone, oldest
/// first; R_true = Exp(dtheta) R_est with dtheta in the world frame. World z is up; gravity
/// is (0, 0, -g). The camera-IMU extrinsics are fixed (not estimated).
///
/// Observability: the transition matrix is built from first estimates (the propagated
/// values, before any update) and the closed-form terms
/// -hat(p_k+1 - p_k - v_k dt - g dt^2 / 2), -hat(v_k+1 - v_k - g dt); measurement
/// Jacobians use each clone's first estimate. The four directions of global yaw and
/// position then stay in the null space of every update, as for the true system.
#include <cstdint>
#include <deque>
#include <map>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/imu_noise.hpp"
#include "clbench/estimation/msckf/measurement.hpp"
#include "clbench/estimation/msckf/msckf_params.hpp"

namespace clb::estimation::msckf {

/// The IMU part of the nominal state at one time.
struct ImuState {
  TimeNs t_ns = 0;
  Mat3 R_w_i = Mat3::Identity();
  Vec3 p_w = Vec3::Zero();
  Vec3 v_w = Vec3::Zero();
  Vec3 b_g = Vec3::Zero();
  Vec3 b_a = Vec3::Zero();
  SE3 T_w_i() const { return makeSE3(R_w_i, p_w); }
  bool allFinite() const;
};

/// Propagates the mean from s.t_ns to `t_ns` with one IMU reading (mean rate, rad/s, and
/// specific force, m/s^2, in the IMU frame over the interval): rotation by the rate, the
/// force applied at the interval's middle rotation. Nothing happens when t_ns <= s.t_ns.
void propagateMean(ImuState& s, TimeNs t_ns, const Vec3& gyro, const Vec3& accel, double gravity);

/// One tracked feature in the newest frame: normalized coordinates (x / z, y / z).
struct FeatureMeasurement {
  std::int64_t id = 0;  ///< stable over the track
  Vec2 left = Vec2::Zero();
  Vec2 right = Vec2::Zero();
  bool has_right = false;
};

/// What one frame's update did.
struct UpdateStats {
  int features = 0;  ///< features observed in the frame (with a stereo match: `stereo`)
  int stereo = 0;
  int tracks_used = 0;  ///< tracks whose constraints were applied
  int rejected_triangulation = 0;
  int rejected_gating = 0;  ///< failed the chi-square test
  int rows = 0;             ///< stacked residual rows before compression
};

class MsckfFilter {
 public:
  MsckfFilter(const MsckfParams& params, const ImuNoise& noise, const StereoRig& rig,
              double focal_px);

  /// Starts at `s` with zero covariance between states and the params' initial sigmas
  /// (tilt and yaw in the world frame); no clones.
  void initialize(const ImuState& s);
  /// Replaces the IMU covariance (15 x 15); precondition: no clones yet.
  void setImuCovariance(const Eigen::Matrix<double, 15, 15>& P);

  /// Propagates mean and covariance to `t_ns` with one reading (see propagateMean).
  void propagate(TimeNs t_ns, const Vec3& gyro, const Vec3& accel);

  /// One frame at the current time: clones the IMU pose, appends the observations to their
  /// tracks, updates with the tracks that ended (not in `features`) and, when the window
  /// is over max_clones, with the tracks reaching back to the oldest clone (the longest
  /// max_tracks_per_update of all these), then removes the oldest clone.
  UpdateStats addFrame(const std::vector<FeatureMeasurement>& features);

  const ImuState& state() const { return x_; }
  const MatX& covariance() const { return P_; }
  std::size_t cloneCount() const { return clones_.size(); }
  /// True while mean and covariance are finite.
  bool healthy() const;

 private:
  struct Clone {
    std::int64_t id;
    ClonePose pose;  ///< current estimate
    ClonePose fej;   ///< first estimate, for the Jacobians
  };
  using Track = std::vector<StereoObservation>;
  UpdateStats update(const std::vector<Track>& tracks);
  /// One track's projected rows (columns over the clones) if it triangulates and
  /// passes the gate.
  bool trackConstraint(const Track& track, MatX& H, VecX& r, UpdateStats& stats) const;
  void applyCorrection(const VecX& dx);
  void removeOldestClone();
  Eigen::Index cloneIndex(std::int64_t id) const;

  MsckfParams params_;
  ImuNoise noise_;
  StereoRig rig_;
  double sigma_normalized_;  // pixel sigma / focal length
  ImuState x_;
  ImuState fej_;  // the IMU state as last propagated, before updates
  MatX P_;
  std::deque<Clone> clones_;
  std::int64_t next_clone_id_ = 0;
  std::map<std::int64_t, Track> tracks_;  // by feature id (ordered: deterministic)
};

}  // namespace clb::estimation::msckf
