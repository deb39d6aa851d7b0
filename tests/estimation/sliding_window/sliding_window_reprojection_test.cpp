// The reprojection residual's analytic Jacobians against numeric derivatives on the
// manifold (right perturbations of the poses, the inverse depth directly).
#include <gtest/gtest.h>

#include "clbench/estimation/sliding_window/marginalization.hpp"
#include "clbench/estimation/sliding_window/reprojection.hpp"

namespace clb::estimation::sliding_window {
namespace {

TEST(SlidingWindowReprojection, AnalyticJacobiansMatchNumeric) {
  Mat3 R_i_c;
  R_i_c << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const SE3 T_i_cl = makeSE3(R_i_c, Vec3(0.1, 0.05, 0.2));
  const SE3 T_i_cr = T_i_cl * makeSE3(Mat3::Identity(), Vec3(0.11, 0, 0));
  const Quat qi(rotationFromRollPitchYaw(0.02, -0.01, 0.3)),
      qj(rotationFromRollPitchYaw(-0.01, 0.03, 0.5));
  double pose_i[7] = {1.0, 2.0, 0.3, qi.x(), qi.y(), qi.z(), qi.w()};
  double pose_j[7] = {1.4, 2.3, 0.31, qj.x(), qj.y(), qj.z(), qj.w()};
  double rho = 0.2;
  const Reprojection r{Vec2(0.1, -0.05), Vec2(0.12, -0.04), T_i_cl, T_i_cr, 240.0};
  Eigen::Vector2d res;
  Eigen::Matrix<double, 2, 7, Eigen::RowMajor> Ji, Jj;
  Eigen::Vector2d Jr;
  double* jac[3] = {Ji.data(), Jj.data(), Jr.data()};
  ASSERT_TRUE(r.evaluate(pose_i, pose_j, &rho, res.data(), jac));
  EXPECT_GT(res.norm(), 1.0);  // not at a zero: the Jacobians are tested away from it

  const double h = 1e-6;
  const auto residualAt = [&](const double* a, const double* b, double d) {
    Eigen::Vector2d out;
    r.evaluate(a, b, &d, out.data(), nullptr);
    return out;
  };
  for (int k = 0; k < 2; ++k) {
    double* pose = k == 0 ? pose_i : pose_j;
    const Eigen::Matrix<double, 2, 6> analytic = (k == 0 ? Ji : Jj) * posePlusJacobian(pose);
    for (int c = 0; c < 6; ++c) {
      double delta[6] = {0, 0, 0, 0, 0, 0}, plus[7], minus[7];
      delta[c] = h;
      posePlus(pose, delta, plus);
      delta[c] = -h;
      posePlus(pose, delta, minus);
      const Eigen::Vector2d numeric =
          k == 0 ? (residualAt(plus, pose_j, rho) - residualAt(minus, pose_j, rho)) / (2 * h)
                 : (residualAt(pose_i, plus, rho) - residualAt(pose_i, minus, rho)) / (2 * h);
      EXPECT_LT((numeric - analytic.col(c)).norm(), 1e-5 * (1.0 + numeric.norm()))
          << "pose " << k << " tangent " << c;
    }
  }
  const Eigen::Vector2d numeric_rho =
      (residualAt(pose_i, pose_j, rho + h) - residualAt(pose_i, pose_j, rho - h)) / (2 * h);
  EXPECT_LT((numeric_rho - Jr).norm(), 1e-5 * (1.0 + numeric_rho.norm()));
}

}  // namespace
}  // namespace clb::estimation::sliding_window
