#include "clbench/estimation/sliding_window/reprojection.hpp"

namespace clb::estimation::sliding_window {

namespace {
using RowJ7 = Eigen::Matrix<double, 2, 7, Eigen::RowMajor>;

/// pinv(d q / d theta) for q * Exp(theta) at theta = 0: 2 Q^T, Q = [w I + hat(v); -v^T].
Eigen::Matrix<double, 3, 4> thetaFromQuaternion(const Quat& q) {
  Eigen::Matrix<double, 4, 3> Q;
  Q.topRows<3>() = q.w() * Mat3::Identity() + hat(q.vec());
  Q.row(3) = -q.vec().transpose();
  return 2.0 * Q.transpose();
}
}  // namespace

bool Reprojection::evaluate(const double* pose_i, const double* pose_j, const double* rho,
                            double* residual, double** jacobians) const {
  const Eigen::Map<const Vec3> Pi(pose_i), Pj(pose_j);
  const Quat Qi = Eigen::Map<const Quat>(pose_i + 3).normalized();
  const Quat Qj = Eigen::Map<const Quat>(pose_j + 3).normalized();
  const Mat3 Ri = Qi.toRotationMatrix(), Rj = Qj.toRotationMatrix();
  const Vec3 ray(obs_a.x(), obs_a.y(), 1.0);
  const Vec3 p_ca = ray / rho[0];
  const Vec3 p_i = T_i_ca.linear() * p_ca + T_i_ca.translation();
  const Vec3 p_w = Ri * p_i + Pi;
  const Vec3 p_j = Rj.transpose() * (p_w - Pj);
  const Mat3 R_cb_i = T_i_cb.linear().transpose();
  const Vec3 p_cb = R_cb_i * (p_j - T_i_cb.translation());
  const double z = p_cb.z();
  residual[0] = sqrt_info * (p_cb.x() / z - obs_b.x());
  residual[1] = sqrt_info * (p_cb.y() / z - obs_b.y());
  if (jacobians == nullptr) return z > 0.0;
  Eigen::Matrix<double, 2, 3> proj;
  proj << 1.0 / z, 0.0, -p_cb.x() / (z * z), 0.0, 1.0 / z, -p_cb.y() / (z * z);
  const Eigen::Matrix<double, 2, 3> A = sqrt_info * proj * R_cb_i;  // d r / d p_j
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowJ7> J(jacobians[0]);
    const Eigen::Matrix<double, 2, 3> dp = A * Rj.transpose();
    J.leftCols<3>() = dp;
    J.rightCols<4>() = (-dp * Ri * hat(p_i)) * thetaFromQuaternion(Qi);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowJ7> J(jacobians[1]);
    J.leftCols<3>() = -A * Rj.transpose();
    J.rightCols<4>() = (A * hat(p_j)) * thetaFromQuaternion(Qj);
  }
  if (jacobians[2] != nullptr) {
    const Vec2 d = A * Rj.transpose() * Ri * T_i_ca.linear() * (-ray / (rho[0] * rho[0]));
    jacobians[2][0] = d.x();
    jacobians[2][1] = d.y();
  }
  return z > 0.0;
}

}  // namespace clb::estimation::sliding_window
