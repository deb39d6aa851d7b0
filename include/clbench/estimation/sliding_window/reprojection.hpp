#pragma once
/// \file The reprojection residual of the sliding window, with analytic Jacobians.
///
/// A landmark anchored in camera a of frame i (normalized observation `obs_a`, inverse
/// depth rho along it) is mapped through the poses of frames i and j (pose blocks: p_w
/// xyz, q_w_i xyzw) into camera b of frame j and compared with `obs_b`:
///   r = sqrt_info * (pi(p_cb) - obs_b),  pi(p) = (p.x / p.z, p.y / p.z),
/// sqrt_info = focal length / pixel sigma. Jacobians are given w.r.t. the ambient pose
/// parameters such that J * posePlusJacobian(x) is the derivative w.r.t. the tangent (dp,
/// dtheta, right perturbation): J_q = J_theta * pinv(dq / dtheta).
#include "clbench/core/geometry.hpp"

namespace clb::estimation::sliding_window {

struct Reprojection {
  Vec2 obs_a = Vec2::Zero();
  Vec2 obs_b = Vec2::Zero();
  SE3 T_i_ca = SE3::Identity();  ///< anchor camera in its IMU frame
  SE3 T_i_cb = SE3::Identity();  ///< observing camera in its IMU frame
  double sqrt_info = 1.0;

  /// `residual`: 2; `jacobians`: null, or {2x7 pose_i, 2x7 pose_j, 2x1 rho} row-major,
  /// each may be null. Returns false when the point is behind camera b.
  bool evaluate(const double* pose_i, const double* pose_j, const double* rho, double* residual,
                double** jacobians) const;
};

}  // namespace clb::estimation::sliding_window
