#include "clbench/estimation/msckf/measurement.hpp"

#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace clb::estimation::msckf {
namespace {

constexpr double kMinZ = 1e-6;

/// d(x/z, y/z)/d(x, y, z) at p.
Eigen::Matrix<double, 2, 3> projectionJacobian(const Vec3& p) {
  const double iz = 1.0 / p.z();
  Eigen::Matrix<double, 2, 3> J;
  J << iz, 0.0, -p.x() * iz * iz, 0.0, iz, -p.y() * iz * iz;
  return J;
}

SE3 cameraPose(const ClonePose& pose, const SE3& T_i_c) {
  return makeSE3(pose.R_w_i, pose.p_w_i) * T_i_c;
}

/// Depth along the first ray of the point closest to both rays: origin o1 + s1 d1 and
/// o2 + s2 d2 (least squares on s).
double rayDepth(const Vec3& o1, const Vec3& d1, const Vec3& o2, const Vec3& d2) {
  Eigen::Matrix<double, 3, 2> A;
  A << d1, -d2;
  const Eigen::Vector2d s = A.colPivHouseholderQr().solve(o2 - o1);
  return s.x();
}

}  // namespace

std::optional<VecX> predictObservation(const ClonePose& pose, const StereoRig& rig, const Vec3& p_w,
                                       bool stereo) {
  VecX z(stereo ? 4 : 2);
  const Vec3 p_cl = cameraPose(pose, rig.T_i_cl).inverse() * p_w;
  if (p_cl.z() <= kMinZ) return std::nullopt;
  z.head<2>() = p_cl.head<2>() / p_cl.z();
  if (stereo) {
    const Vec3 p_cr = cameraPose(pose, rig.T_i_cr).inverse() * p_w;
    if (p_cr.z() <= kMinZ) return std::nullopt;
    z.tail<2>() = p_cr.head<2>() / p_cr.z();
  }
  return z;
}

void observationJacobians(const ClonePose& pose, const StereoRig& rig, const Vec3& p_w, bool stereo,
                          Eigen::Ref<MatX> H_x, Eigen::Ref<MatX> H_f) {
  // p_c = R_w_c^T (p_w - p_w_c); with R = Exp(dtheta) R_est and p_w_i + dp:
  // dp_c = R_w_c^T (hat(p_w - p_w_i) dtheta - dp + df)
  const Mat3 lever = hat(p_w - pose.p_w_i);
  const auto block = [&](const SE3& T_i_c, int row) {
    const SE3 T_w_c = cameraPose(pose, T_i_c);
    const Mat3 Rt = T_w_c.linear().transpose();
    const Eigen::Matrix<double, 2, 3> Jp = projectionJacobian(T_w_c.inverse() * p_w) * Rt;
    H_x.block<2, 3>(row, 0) = Jp * lever;
    H_x.block<2, 3>(row, 3) = -Jp;
    H_f.block<2, 3>(row, 0) = Jp;
  };
  block(rig.T_i_cl, 0);
  if (stereo) block(rig.T_i_cr, 2);
}

std::optional<Vec3> triangulate(const std::vector<ClonePose>& poses,
                                const std::vector<StereoObservation>& observations,
                                const StereoRig& rig, const TriangulationLimits& limits) {
  if (observations.empty() || poses.size() != observations.size()) return std::nullopt;
  // every camera relative to the anchor (the first left camera): T_c_a
  const SE3 T_w_a = cameraPose(poses[0], rig.T_i_cl);
  struct View {
    Mat3 R_c_a;
    Vec3 t_c_a;
    Vec2 z;
  };
  std::vector<View> views;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const StereoObservation& o = observations[k];
    const SE3 T_c_a = cameraPose(poses[k], rig.T_i_cl).inverse() * T_w_a;
    views.push_back({T_c_a.linear(), T_c_a.translation(), o.left});
    if (o.has_right) {
      const SE3 T_cr_a = cameraPose(poses[k], rig.T_i_cr).inverse() * T_w_a;
      views.push_back({T_cr_a.linear(), T_cr_a.translation(), o.right});
    }
  }
  if (views.size() < 2) return std::nullopt;

  // initial depth: the anchor's left ray against its right ray, else the last left ray
  const StereoObservation& o0 = observations[0];
  const Vec3 d0(o0.left.x(), o0.left.y(), 1.0);
  const View& other = o0.has_right ? views[1] : views.back();
  const Mat3 R_a_c = other.R_c_a.transpose();
  double depth =
      rayDepth(Vec3::Zero(), d0, -R_a_c * other.t_c_a, R_a_c * Vec3(other.z.x(), other.z.y(), 1.0));
  if (!std::isfinite(depth) || depth < limits.min_depth || depth > limits.max_depth) depth = 5.0;

  Vec3 x(o0.left.x(), o0.left.y(), 1.0 / depth);  // alpha, beta, rho
  const auto cost = [&](const Vec3& s, Eigen::Matrix3d* JtJ, Vec3* Jtr) {
    double c = 0.0;
    if (JtJ != nullptr) {
      JtJ->setZero();
      Jtr->setZero();
    }
    for (const View& v : views) {
      const Vec3 g = v.R_c_a * Vec3(s.x(), s.y(), 1.0) + s.z() * v.t_c_a;
      if (g.z() <= kMinZ) return std::numeric_limits<double>::infinity();
      const Vec2 e = g.head<2>() / g.z() - v.z;
      c += e.squaredNorm();
      if (JtJ != nullptr) {
        Mat3 dg;
        dg << v.R_c_a.col(0), v.R_c_a.col(1), v.t_c_a;
        const Eigen::Matrix<double, 2, 3> J = projectionJacobian(g) * dg;
        *JtJ += J.transpose() * J;
        *Jtr += J.transpose() * e;
      }
    }
    return c;
  };
  double lambda = 1e-3;
  Eigen::Matrix3d JtJ;
  Vec3 Jtr;
  double c = cost(x, &JtJ, &Jtr);
  for (int it = 0; it < limits.iterations && std::isfinite(c); ++it) {
    Eigen::Matrix3d A = JtJ;
    A.diagonal() *= 1.0 + lambda;
    const Vec3 step = -A.ldlt().solve(Jtr);
    const Vec3 x_new = x + step;
    const double c_new = cost(x_new, nullptr, nullptr);
    if (c_new < c) {
      x = x_new;
      lambda = std::max(lambda / 10.0, 1e-10);
      c = cost(x, &JtJ, &Jtr);
      if (step.norm() < 1e-9) break;
    } else {
      lambda *= 10.0;
    }
  }
  if (!std::isfinite(c) || !(x.z() > 0.0)) return std::nullopt;
  const double anchor_depth = 1.0 / x.z();
  if (anchor_depth < limits.min_depth || anchor_depth > limits.max_depth) return std::nullopt;
  if (std::sqrt(c / static_cast<double>(views.size())) > limits.max_rms_normalized)
    return std::nullopt;
  for (const View& v : views) {
    const Vec3 g = v.R_c_a * Vec3(x.x(), x.y(), 1.0) + x.z() * v.t_c_a;
    if (g.z() / x.z() < limits.min_depth) return std::nullopt;
  }
  return T_w_a * Vec3(x.x() * anchor_depth, x.y() * anchor_depth, anchor_depth);
}

void projectOnFeatureNullspace(const MatX& H_f, MatX& H_x, VecX& r, MatX* S) {
  const Eigen::Index m = H_f.rows();
  const Eigen::HouseholderQR<MatX> qr(H_f);
  // Q^T H_f = [R; 0]: the last m - 3 rows of Q^T span the left null space of H_f
  H_x.applyOnTheLeft(qr.householderQ().adjoint());
  r.applyOnTheLeft(qr.householderQ().adjoint());
  H_x = H_x.bottomRows(m - 3).eval();
  r = r.tail(m - 3).eval();
  if (S != nullptr) {
    S->applyOnTheLeft(qr.householderQ().adjoint());
    S->applyOnTheRight(qr.householderQ());
    *S = S->bottomRightCorner(m - 3, m - 3).eval();
  }
}

double chiSquareQuantile95(int dof) {
  static constexpr std::array<double, 30> kTable = {
      3.841,  5.991,  7.815,  9.488,  11.070, 12.592, 14.067, 15.507, 16.919, 18.307,
      19.675, 21.026, 22.362, 23.685, 24.996, 26.296, 27.587, 28.869, 30.144, 31.410,
      32.671, 33.924, 35.172, 36.415, 37.652, 38.885, 40.113, 41.337, 42.557, 43.773};
  if (dof < 1) return 0.0;
  if (dof <= 30) return kTable[static_cast<std::size_t>(dof - 1)];
  const double k = dof;
  const double c = 2.0 / (9.0 * k);
  constexpr double kZ95 = 1.644853627;
  return k * std::pow(1.0 - c + kZ95 * std::sqrt(c), 3.0);
}

}  // namespace clb::estimation::msckf
