#pragma once
/// \file The IMU's orientation from its gyro alone, integrated from the start.
///
/// A fused or visual estimate's heading drifts with its map; the gyro's does not depend
/// on the map, only on the gyro's noise: its white noise makes the integrated angle a
/// random walk (variance n_g^2 t) and its bias random walk a faster one (w_g^2 t^3 / 3),
/// with n_g and w_g the Kalibr noise density and bias random walk and t the time since
/// the start. With a good gyro (the ADIS16448: 4e-4 and 3e-6) that is 0.25 deg after
/// 100 s, a heading reference that a map-anchored one drifts past (docs/estimators/orb.md).
/// The bias is held at the start's value (what the start measured, or zero).
#include <deque>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/imu_noise.hpp"

namespace clb::estimation {

class GyroAttitude {
 public:
  /// Starts at `t_ns` with the IMU's orientation R_w_imu and the gyro bias `b_g` (rad/s).
  void initialize(TimeNs t_ns, const Mat3& R_w_imu, const Vec3& b_g);
  bool initialized() const { return !history_.empty(); }
  /// One gyro reading, the mean rate over the interval since the previous one (rad/s,
  /// IMU frame). Readings not after the newest are ignored.
  void addGyro(TimeNs t_ns, const Vec3& gyro);
  /// R_w_imu at `t_ns`: between readings the next reading's rate; past the newest, the
  /// newest rate; before the kept history (`history_s`), the oldest kept state.
  Mat3 at(TimeNs t_ns) const;
  /// rad, std dev of the integrated heading (rotation about any axis) at `t_ns`.
  double sigmaRad(TimeNs t_ns, const ImuNoise& noise) const;

  static constexpr double kHistoryS = 2.0;  ///< s of states kept for lookups into the past

 private:
  struct State {
    TimeNs t_ns = 0;
    Mat3 R_w_imu = Mat3::Identity();
    Vec3 rate = Vec3::Zero();  ///< bias-corrected rate of the interval ending at t_ns
  };
  std::deque<State> history_;  ///< oldest first
  TimeNs t0_ns_ = 0;
  Vec3 b_g_ = Vec3::Zero();
};

}  // namespace clb::estimation
