#pragma once
/// \file The stereo measurement model of the `msckf` filter: prediction, Jacobians,
/// triangulation of a feature track, and the projection onto the left null space of the
/// feature Jacobian.
///
/// Frames: world w (z up), IMU i, left camera optical frame cl, right camera cr (z
/// forward, x right, y down). A clone is the IMU pose (R_w_i, p_w_i) at a frame's capture.
/// Its error state is (dtheta, dp), 6 entries: R_true = Exp(dtheta) R_est (dtheta in the
/// world frame), p_true = p_est + dp. Observations are normalized image coordinates
/// (x / z, y / z) of the undistorted, rectified cameras.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "clbench/core/geometry.hpp"

namespace clb::estimation::msckf {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

/// The stereo cameras in the IMU frame (fixed extrinsics).
struct StereoRig {
  SE3 T_i_cl = SE3::Identity();
  SE3 T_i_cr = SE3::Identity();
};

/// The IMU pose of one clone.
struct ClonePose {
  Mat3 R_w_i = Mat3::Identity();
  Vec3 p_w_i = Vec3::Zero();
};

/// One observation of a feature in one clone: normalized coordinates.
struct StereoObservation {
  std::int64_t clone_id = 0;
  Vec2 left = Vec2::Zero();
  Vec2 right = Vec2::Zero();
  bool has_right = false;
  int rows() const { return has_right ? 4 : 2; }
};

/// The point `p_w` in the left camera of `pose` (and the right one): (x/z, y/z) stacked,
/// 2 or 4 entries. nullopt when the point is not in front of a camera (z <= 1e-6 m).
std::optional<VecX> predictObservation(const ClonePose& pose, const StereoRig& rig, const Vec3& p_w,
                                       bool stereo);

/// Jacobians of `predictObservation` at (`pose`, `p_w`): H_x (rows x 6) with respect to the
/// clone's error (dtheta, dp), H_f (rows x 3) with respect to p_w. Precondition: the point
/// is in front of the cameras.
void observationJacobians(const ClonePose& pose, const StereoRig& rig, const Vec3& p_w, bool stereo,
                          Eigen::Ref<MatX> H_x, Eigen::Ref<MatX> H_f);

/// Limits of a triangulation.
struct TriangulationLimits {
  int iterations = 10;
  double min_depth = 0.2;            ///< m, in every observing camera
  double max_depth = 40.0;           ///< m, in the anchor (first) camera
  double max_rms_normalized = 0.01;  ///< RMS reprojection error, normalized units
};

/// The world position of a feature from its observations, `poses[k]` being the clone of
/// `observations[k]`: Gauss-Newton on inverse depth (alpha, beta, rho) in the first left
/// camera, all left and right observations with unit weight. nullopt when it fails a limit.
std::optional<Vec3> triangulate(const std::vector<ClonePose>& poses,
                                const std::vector<StereoObservation>& observations,
                                const StereoRig& rig, const TriangulationLimits& limits);

/// Projects the linearized residual r = H_x dx + H_f df + n onto the left null space of H_f
/// (M x 3, full column rank): with A the M x (M - 3) orthonormal complement of H_f's
/// columns, H_x <- A^T H_x and r <- A^T r, so the result no longer depends on df. The
/// noise stays white with the same sigma (A is orthonormal). When `S` is given (M x M), it
/// becomes A^T S A. Precondition: M > 3.
void projectOnFeatureNullspace(const MatX& H_f, MatX& H_x, VecX& r, MatX* S = nullptr);

/// The 0.95 quantile of the chi-square distribution with `dof` degrees of freedom: a table
/// up to 30, Wilson-Hilferty beyond (relative error below 1e-3 there).
double chiSquareQuantile95(int dof);

}  // namespace clb::estimation::msckf
