#pragma once
// Internal to clb::estimation::sliding_window: the Ceres pieces of the window optimizer.
// Parameter blocks: a pose is 7 doubles (p_w xyz, q_w_i xyzw, Eigen's coefficient order)
// on the manifold R^3 x SO(3) with the right perturbation q Exp(dtheta) (tangent: dp,
// dtheta); a speed-bias block is 9 doubles (v_w, b_a, b_g); a landmark is one inverse
// depth in its anchor camera.
#include <vector>

#include <ceres/ceres.h>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/sliding_window/marginalization.hpp"
#include "clbench/estimation/sliding_window/preintegration.hpp"
#include "clbench/estimation/sliding_window/reprojection.hpp"

namespace clb::estimation::sliding_window::internal {

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseSize; }
  int TangentSize() const override { return kPoseTangent; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// IMU preintegration residual (15, whitened) between frames i and j; blocks pose_i,
/// speed-bias_i, pose_j, speed-bias_j.
struct ImuResidual {
  ImuResidual(const Preintegration* p, double gravity);
  template <typename T>
  bool operator()(const T* pose_i, const T* sb_i, const T* pose_j, const T* sb_j, T* out) const;

  const Preintegration* p;
  double gravity;
  Mat15 sqrt_info;
};

/// The reprojection residual (see reprojection.hpp) as a Ceres cost: blocks pose_i,
/// pose_j, rho.
class ReprojectionCost final : public ceres::SizedCostFunction<2, 7, 7, 1> {
 public:
  explicit ReprojectionCost(const Reprojection& r) : r_(r) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    r_.evaluate(parameters[0], parameters[1], parameters[2], residuals, jacobians);
    return true;
  }

 private:
  Reprojection r_;
};

/// The right-camera observation of the anchor frame itself: depends on rho only.
struct StereoResidual {
  template <typename T>
  bool operator()(const T* rho, T* out) const;

  Vec2 obs_l, obs_r;
  SE3 T_cr_cl;
  double sqrt_info;
};

/// The marginalization prior r0 + J (x - x0), with an analytic Jacobian.
class PriorCost final : public ceres::CostFunction {
 public:
  PriorCost(std::vector<PriorBlock> blocks, LinearPrior prior);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const std::vector<PriorBlock>& blocks() const { return blocks_; }
  const LinearPrior& prior() const { return prior_; }

 private:
  std::vector<PriorBlock> blocks_;
  LinearPrior prior_;
};

/// One factor to marginalize: its cost, loss and blocks, pose flags by block.
struct MarginalFactor {
  ceres::CostFunction* cost = nullptr;
  ceres::LossFunction* loss = nullptr;
  std::vector<double*> blocks;
  std::vector<bool> pose;
};

/// Linearizes `factors` at the current parameter values (in tangent coordinates, robust
/// losses applied as weights) and marginalizes the blocks in `drop`; the kept blocks, in
/// the order they first appear, carry the prior.
struct MarginalResult {
  std::vector<PriorBlock> kept;
  LinearPrior prior;
};
MarginalResult marginalizeFactors(const std::vector<MarginalFactor>& factors,
                                  const std::vector<double*>& drop);

// ---------------------------------------------------------------- templates

template <typename T>
bool ImuResidual::operator()(const T* pose_i, const T* sb_i, const T* pose_j, const T* sb_j,
                             T* out) const {
  using V3 = Eigen::Matrix<T, 3, 1>;
  using Q = Eigen::Quaternion<T>;
  const Eigen::Map<const V3> Pi(pose_i), Pj(pose_j);
  const Eigen::Map<const Q> Qi(pose_i + 3), Qj(pose_j + 3);
  const Eigen::Map<const V3> Vi(sb_i), Bai(sb_i + 3), Bgi(sb_i + 6);
  const Eigen::Map<const V3> Vj(sb_j), Baj(sb_j + 3), Bgj(sb_j + 6);
  const Mat15& J = p->jacobian();
  const V3 dba = Bai - p->linearizationBa().cast<T>();
  const V3 dbg = Bgi - p->linearizationBg().cast<T>();
  const V3 alpha = p->alpha().cast<T>() + J.block<3, 3>(kAlpha, kBa).cast<T>() * dba +
                   J.block<3, 3>(kAlpha, kBg).cast<T>() * dbg;
  const V3 beta = p->beta().cast<T>() + J.block<3, 3>(kBeta, kBa).cast<T>() * dba +
                  J.block<3, 3>(kBeta, kBg).cast<T>() * dbg;
  const V3 half = T(0.5) * (J.block<3, 3>(kTheta, kBg).cast<T>() * dbg);
  const Q gamma = p->gamma().cast<T>() * Q(T(1), half.x(), half.y(), half.z()).normalized();
  const T dt = T(p->dt());
  const V3 g(T(0), T(0), T(-gravity));
  const Q Qi_inv = Qi.conjugate();
  Eigen::Matrix<T, 15, 1> r;
  r.template segment<3>(kAlpha) = Qi_inv * (Pj - Pi - Vi * dt - T(0.5) * g * dt * dt) - alpha;
  const Q dq = gamma.conjugate() * (Qi_inv * Qj);
  r.template segment<3>(kTheta) = T(2) * dq.vec();
  r.template segment<3>(kBeta) = Qi_inv * (Vj - Vi - g * dt) - beta;
  r.template segment<3>(kBa) = Baj - Bai;
  r.template segment<3>(kBg) = Bgj - Bgi;
  Eigen::Map<Eigen::Matrix<T, 15, 1>>{out} = sqrt_info.cast<T>() * r;
  return true;
}

template <typename T>
bool StereoResidual::operator()(const T* rho, T* out) const {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const V3 p_cl = V3(T(obs_l.x()), T(obs_l.y()), T(1)) / rho[0];
  const V3 p_cr = T_cr_cl.linear().cast<T>() * p_cl + T_cr_cl.translation().cast<T>();
  out[0] = T(sqrt_info) * (p_cr.x() / p_cr.z() - T(obs_r.x()));
  out[1] = T(sqrt_info) * (p_cr.y() / p_cr.z() - T(obs_r.y()));
  return true;
}

}  // namespace clb::estimation::sliding_window::internal
