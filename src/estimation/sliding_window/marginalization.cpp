#include "clbench/estimation/sliding_window/marginalization.hpp"

#include <Eigen/Eigenvalues>

#include "clbench/core/error.hpp"
#include "clbench/core/geometry.hpp"

namespace clb::estimation::sliding_window {

LinearPrior marginalize(const Eigen::MatrixXd& H_full, const Eigen::VectorXd& g_full, int kept,
                        int diagonal, double eps) {
  const int n_full = static_cast<int>(H_full.rows());
  CLB_CHECK(H_full.cols() == n_full && g_full.size() == n_full && kept > 0 && diagonal >= 0 &&
                kept <= n_full - diagonal,
            "marginalize: bad sizes");
  // the diagonal tail first: each entry's Schur complement is a rank-one update
  const int n = n_full - diagonal;
  Eigen::MatrixXd H = H_full.topLeftCorner(n, n);
  Eigen::VectorXd g = g_full.head(n);
  const double scale = H_full.diagonal().cwiseAbs().maxCoeff();
  for (int i = n; i < n_full; ++i) {
    const double h = H_full(i, i);
    if (!(h > eps * scale)) continue;
    const Eigen::VectorXd c = H_full.col(i).head(n);
    H.noalias() -= c * c.transpose() / h;
    g -= c * (g_full(i) / h);
  }
  const int d = n - kept;
  Eigen::MatrixXd Hs = H.topLeftCorner(kept, kept);
  Eigen::VectorXd gs = g.head(kept);
  if (d > 0) {
    // H_dd^-1 by eigen-decomposition, dropping null directions
    const Eigen::MatrixXd Hdd =
        0.5 * (H.bottomRightCorner(d, d) + H.bottomRightCorner(d, d).transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hdd);
    const double top = std::max(es.eigenvalues().maxCoeff(), 0.0);
    const Eigen::VectorXd inv =
        (es.eigenvalues().array() > eps * top && es.eigenvalues().array() > 0.0)
            .select(es.eigenvalues().cwiseInverse(), 0.0);
    const Eigen::MatrixXd Hdd_inv =
        es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::MatrixXd Hkd = H.topRightCorner(kept, d);
    Hs -= Hkd * Hdd_inv * Hkd.transpose();
    gs -= Hkd * Hdd_inv * g.tail(d);
  }
  Hs = 0.5 * (Hs + Hs.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hs);
  const double top = std::max(es.eigenvalues().maxCoeff(), 0.0);
  std::vector<int> rows;
  for (int i = 0; i < kept; ++i) {
    if (es.eigenvalues()(i) > eps * top && es.eigenvalues()(i) > 0.0) rows.push_back(i);
  }
  LinearPrior p;
  p.J.resize(static_cast<Eigen::Index>(rows.size()), kept);
  p.r0.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double s = std::sqrt(es.eigenvalues()(rows[k]));
    const Eigen::VectorXd v = es.eigenvectors().col(rows[k]);
    p.J.row(static_cast<Eigen::Index>(k)) = s * v.transpose();
    p.r0(static_cast<Eigen::Index>(k)) = v.dot(gs) / s;
  }
  return p;
}

Eigen::Matrix<double, 3, 4> quaternionLeftProductVec(const Quat& a) {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = a.w() * Mat3::Identity() + hat(a.vec());
  m.col(3) = a.vec();
  return m;
}

void posePlus(const double* x, const double* delta, double* x_plus_delta) {
  const Eigen::Map<const Vec3> p(x), dp(delta), dtheta(delta + 3);
  const Eigen::Map<const Quat> q(x + 3);
  Eigen::Map<Vec3>{x_plus_delta} = p + dp;
  Eigen::Map<Quat>{x_plus_delta + 3} = (q * Quat(expSO3(dtheta))).normalized();
}

Eigen::Matrix<double, 7, 6, Eigen::RowMajor> posePlusJacobian(const double* x) {
  const Eigen::Map<const Quat> q(x + 3);
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> J =
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor>::Zero();
  J.topLeftCorner<3, 3>().setIdentity();
  // q * (dtheta / 2, 1): vector part q.w I + hat(q.v), real part -q.v^T, times 1/2
  J.block<3, 3>(3, 3) = 0.5 * (q.w() * Mat3::Identity() + hat(q.vec()));
  J.block<1, 3>(6, 3) = -0.5 * q.vec().transpose();
  return J;
}

Eigen::VectorXd tangentDifference(const PriorBlock& b, const double* x) {
  Eigen::VectorXd d(b.tangent());
  if (!b.pose) {
    for (int i = 0; i < b.ambient(); ++i) d(i) = x[i] - b.x0[static_cast<std::size_t>(i)];
    return d;
  }
  const Eigen::Map<const Quat> q0(b.x0.data() + 3), q(x + 3);
  const Quat dq = q0.conjugate() * q;
  d.head<3>() = Eigen::Map<const Vec3>(x) - Eigen::Map<const Vec3>(b.x0.data());
  d.tail<3>() = (dq.w() >= 0.0 ? 2.0 : -2.0) * dq.vec();
  return d;
}

void evaluatePrior(const std::vector<PriorBlock>& blocks, const LinearPrior& prior,
                   double const* const* parameters, double* residuals, double** jacobians) {
  const Eigen::Index rows = prior.r0.size();
  Eigen::VectorXd dx(prior.J.cols());
  Eigen::Index offset = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    dx.segment(offset, blocks[k].tangent()) = tangentDifference(blocks[k], parameters[k]);
    offset += blocks[k].tangent();
  }
  Eigen::Map<Eigen::VectorXd>{residuals, rows} = prior.r0 + prior.J * dx;
  if (jacobians == nullptr) return;
  offset = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const PriorBlock& b = blocks[k];
    if (jacobians[k] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jk(
          jacobians[k], rows, b.ambient());
      const auto Jt = prior.J.middleCols(offset, b.tangent());
      if (!b.pose) {
        Jk = Jt;
      } else {
        const Eigen::Map<const Quat> q0(b.x0.data() + 3), q(parameters[k] + 3);
        const double s = (q0.conjugate() * q).w() >= 0.0 ? 2.0 : -2.0;
        Jk.leftCols<3>() = Jt.leftCols<3>();
        Jk.rightCols<4>() = Jt.rightCols<3>() * (s * quaternionLeftProductVec(q0.conjugate()));
      }
    }
    offset += b.tangent();
  }
}

}  // namespace clb::estimation::sliding_window
