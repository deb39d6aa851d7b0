#pragma once
/// \file Sparse image alignment: the relative pose of two frames from the photometric
/// error of small patches around reference features of known depth, inverse
/// compositional, coarse to fine over the pyramid, with Huber weights.
///
/// The warp of a reference feature with point p_ref (reference camera frame) is
/// u_cur = pi(T_cur_ref p_ref). The inverse-compositional step perturbs the reference
/// side, I_ref(pi(Exp(xi) p_ref)), xi = (rho, phi) with Exp(xi) p ~ p + rho + phi x p,
/// so the Jacobians are computed once per level; the update is T_cur_ref <- T_cur_ref
/// Exp(xi)^-1.
#include <vector>

#include <Eigen/Core>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/direct/image_pyramid.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::direct {

using Row6 = Eigen::Matrix<double, 1, 6>;
using Mat26 = Eigen::Matrix<double, 2, 6>;

/// d pi(Exp(xi) p) / d xi at xi = 0, in level-0 pixels; p in the camera frame, z > 0.
Mat26 projectionJacobian(const Vec3& p, double fx, double fy);

/// d I(pi(Exp(xi) p) / 2^level) / d xi at xi = 0, given the image gradient `grad` (gray
/// levels per level-`level` pixel) at the projection.
Row6 photometricJacobian(const Vec2& grad, const Vec3& p, double fx, double fy, int level);

/// A reference feature: its level-0 pixel and its point in the reference camera frame.
struct AlignmentPoint {
  Vec2 px_ref;
  Vec3 p_ref;
};

struct AlignmentResult {
  bool converged = false;  ///< false when too few patches were usable at some level
  int patches = 0;         ///< patches used at the finest level
  double rms = 0.0;        ///< gray levels, RMS photometric error at the finest level
};

struct SparseAlignmentOptions {
  int max_level = 3;
  int min_level = 1;
  int iterations = 12;
  double huber_k = 1.345;
  int min_patches = 10;
  /// A motion prior (SVO 2.0's motion priors): the cost gains 1/2 r' L r, r =
  /// Log(prior^-1 T_cur_ref), L = diag(1/sigma_p^2, 1/sigma_q^2) scaled by the squared
  /// robust sigma of the photometric error; none when `has_prior` is false.
  bool has_prior = false;
  SE3 prior_T_cur_ref = SE3::Identity();
  double prior_sigma_p = 0.01;    ///< m
  double prior_sigma_q = 0.0035;  ///< rad
};

/// Keeps its buffers between calls (no allocation once warmed up).
class SparseAligner {
 public:
  static constexpr int kPatch = 4;  ///< patch side, px at the level

  explicit SparseAligner(const sensors::CameraParams& camera) : camera_(camera) {}

  /// Refines `T_cur_ref` (maps the reference camera frame to the current one).
  AlignmentResult align(const Pyramid& ref, const Pyramid& cur,
                        const std::vector<AlignmentPoint>& points,
                        const SparseAlignmentOptions& options, SE3& T_cur_ref);

 private:
  // one level: returns the patches used, or 0 when too few
  int alignLevel(const cv::Mat& ref, const cv::Mat& cur, int level,
                 const std::vector<AlignmentPoint>& points, const SparseAlignmentOptions& options,
                 SE3& T_cur_ref, double& rms);

  sensors::CameraParams camera_;
  std::vector<float> ref_values_;  // kPatch^2 per usable point
  std::vector<Row6> jacobians_;    // kPatch^2 per usable point
  std::vector<int> used_;          // index into points of each usable patch
  std::vector<float> residuals_;
  std::vector<float> abs_sorted_;
  double huber_ = 1.0;  // the level's Huber threshold, gray levels
};

}  // namespace clb::estimation::direct
