#pragma once
/// \file IMU preintegration on the manifold between two keyframes (our implementation
/// after Forster et al. 2017 and the VINS-Mono design, not those programs).
///
/// Between keyframes i and j the IMU readings, corrected by the linearization biases
/// (b_a, b_g), are integrated into the relative motion in frame i:
///   alpha = R_i^T (p_j - p_i - v_i dt - 1/2 g_w dt^2), beta = R_i^T (v_j - v_i - g_w dt),
///   gamma = R_i^T R_j,
/// with each reading's rotation applied as Exp(w dt) and its specific force at the
/// interval's middle rotation (the reading convention of clb::sensors). The error state
/// is ordered (alpha, theta, beta, b_a, b_g), 15 entries, theta a right perturbation of
/// gamma. Alongside: its covariance from the Kalibr noise densities and the Jacobian of
/// the error state w.r.t. the linearization biases (first-order bias correction).
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/imu_noise.hpp"

namespace clb::estimation::sliding_window {

using Mat15 = Eigen::Matrix<double, 15, 15>;
using Vec15 = Eigen::Matrix<double, 15, 1>;

/// Preintegration uses the noise densities of `ImuNoise` (imu_noise.hpp); gravity enters
/// the residuals, not the preintegrated terms.
/// Offsets of the error-state blocks.
inline constexpr int kAlpha = 0, kTheta = 3, kBeta = 6, kBa = 9, kBg = 12;

class Preintegration {
 public:
  /// Starts an empty preintegration with linearization biases `b_a` (m/s^2), `b_g` (rad/s).
  Preintegration(const ImuNoise& noise, const Vec3& b_a, const Vec3& b_g);

  /// Integrates one reading held over `dt_s` > 0 seconds (rate rad/s, specific force m/s^2
  /// in the IMU frame).
  void integrate(double dt_s, const Vec3& gyro, const Vec3& accel);
  /// Appends all readings of `other` (which must start where this one ends).
  void append(const Preintegration& other);
  /// Integrates the stored readings again with new linearization biases.
  void repropagate(const Vec3& b_a, const Vec3& b_g);

  double dt() const { return dt_; }
  const Vec3& alpha() const { return alpha_; }
  const Vec3& beta() const { return beta_; }
  const Quat& gamma() const { return gamma_; }
  const Vec3& linearizationBa() const { return b_a_; }
  const Vec3& linearizationBg() const { return b_g_; }
  /// Covariance of the error state (alpha, theta, beta, b_a, b_g).
  const Mat15& covariance() const { return P_; }
  /// d(error state) / d(error state at the start, including the biases); the bias
  /// Jacobians are the columns kBa, kBg.
  const Mat15& jacobian() const { return J_; }

  /// The preintegrated terms corrected to first order for biases (b_a, b_g).
  Vec3 correctedAlpha(const Vec3& b_a, const Vec3& b_g) const;
  Vec3 correctedBeta(const Vec3& b_a, const Vec3& b_g) const;
  Quat correctedGamma(const Vec3& b_g) const;

 private:
  struct Reading {
    double dt_s;
    Vec3 gyro;
    Vec3 accel;
  };
  void step(const Reading& m);

  ImuNoise noise_;
  Vec3 b_a_, b_g_;
  double dt_ = 0.0;
  Vec3 alpha_ = Vec3::Zero();
  Vec3 beta_ = Vec3::Zero();
  Quat gamma_ = Quat::Identity();
  Mat15 P_ = Mat15::Zero();
  Mat15 J_ = Mat15::Identity();
  std::vector<Reading> readings_;
};

}  // namespace clb::estimation::sliding_window

namespace clb::estimation::sliding_window {

/// The navigation state of the IMU frame: orientation q_w_i, position and velocity in the
/// world (z up, gravity (0, 0, -g)), and the biases.
struct NavState {
  TimeNs t_ns = 0;
  Quat q_w_i = Quat::Identity();
  Vec3 p_w = Vec3::Zero();
  Vec3 v_w = Vec3::Zero();
  Vec3 b_a = Vec3::Zero();  ///< m/s^2
  Vec3 b_g = Vec3::Zero();  ///< rad/s
};

/// Propagates `s` by one reading held over `dt_s` seconds (the same integration as the
/// preintegration: rotation by Exp(w dt), force at the middle rotation); advances t_ns by
/// `dt_ns`.
void propagate(NavState& s, TimeNs dt_ns, const Vec3& gyro, const Vec3& accel, double gravity);

/// The state at the end of `p`, integrated from `s` (p's biases are ignored: its
/// preintegrated terms are corrected to `s`'s biases).
NavState predict(const NavState& s, const Preintegration& p, double gravity);

}  // namespace clb::estimation::sliding_window
