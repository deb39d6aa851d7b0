// The marginalization prior of the sliding window: on a linear-Gaussian problem it
// reproduces the full problem's solution; its analytic Jacobian against numeric ones.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/estimation/sliding_window/marginalization.hpp"

namespace clb::estimation::sliding_window {
namespace {

Eigen::MatrixXd randomMatrix(Rng& rng, int rows, int cols) {
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = rng.gaussian();
  }
  return m;
}

TEST(SlidingWindowMarginalization, PriorReproducesTheFullSolution) {
  // x = (kept k: 4, dropped d: 3); factor A touches both, factor C only the kept part.
  Rng rng(11);
  const int k = 4, d = 3;
  const Eigen::MatrixXd A = randomMatrix(rng, 8, k + d);
  const Eigen::VectorXd a = randomMatrix(rng, 8, 1);
  const Eigen::MatrixXd C = randomMatrix(rng, 3, k);
  const Eigen::VectorXd c = randomMatrix(rng, 3, 1);
  // full problem: min |A x - a|^2 + |C x_k - c|^2
  Eigen::MatrixXd Hf = A.transpose() * A;
  Hf.topLeftCorner(k, k) += C.transpose() * C;
  Eigen::VectorXd bf = A.transpose() * a;
  bf.head(k) += C.transpose() * c;
  const Eigen::VectorXd x_full = Hf.ldlt().solve(bf);

  // marginalize x_d out of factor A, linearized at a point x0 that is not the optimum
  const Eigen::VectorXd x0 = randomMatrix(rng, k + d, 1);
  const Eigen::VectorXd e0 = A * x0 - a;  // residual at x0, Jacobian A
  const LinearPrior prior = marginalize(A.transpose() * A, A.transpose() * e0, k);
  EXPECT_EQ(prior.J.rows(), k);
  // reduced problem in x_k: min |r0 + J (x_k - x0_k)|^2 + |C x_k - c|^2
  const Eigen::MatrixXd Hr = prior.J.transpose() * prior.J + C.transpose() * C;
  const Eigen::VectorXd br =
      prior.J.transpose() * (prior.J * x0.head(k) - prior.r0) + C.transpose() * c;
  const Eigen::VectorXd x_reduced = Hr.ldlt().solve(br);
  EXPECT_LT((x_reduced - x_full.head(k)).norm(), 1e-9 * (1.0 + x_full.norm()));
  // and the marginal covariance of x_k equals the full problem's
  EXPECT_LT((Hr.inverse() - Hf.inverse().topLeftCorner(k, k)).norm(), 1e-9);
}

TEST(SlidingWindowMarginalization, DiagonalTailIsEliminatedExactly) {
  // x = (kept 3, state 2, landmarks 4); each landmark factor sees the kept part, the
  // state and its own landmark, so the landmarks' information block is diagonal
  Rng rng(13);
  const int k = 3, s = 2, l = 4, n = k + s + l;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < l; ++i) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2, n);
    A.leftCols(k + s) = randomMatrix(rng, 2, k + s);
    A.col(k + s + i) = randomMatrix(rng, 2, 1);
    const Eigen::VectorXd e = randomMatrix(rng, 2, 1);
    H += A.transpose() * A;
    g += A.transpose() * e;
  }
  H.topLeftCorner(k + s, k + s) += Eigen::MatrixXd::Identity(k + s, k + s);
  const LinearPrior dense = marginalize(H, g, k);
  const LinearPrior tail = marginalize(H, g, k, l);
  EXPECT_LT((dense.J.transpose() * dense.J - tail.J.transpose() * tail.J).norm(), 1e-9);
  EXPECT_LT((dense.J.transpose() * dense.r0 - tail.J.transpose() * tail.r0).norm(), 1e-9);
}

TEST(SlidingWindowMarginalization, RankDeficientDirectionsAreDropped) {
  // a factor that sees only the sum of two kept variables
  Eigen::MatrixXd H(2, 2);
  H << 1, 1, 1, 1;
  const LinearPrior p = marginalize(H, Eigen::Vector2d(0.5, 0.5), 2);
  ASSERT_EQ(p.J.rows(), 1);
  EXPECT_LT((p.J.transpose() * p.J - H).norm(), 1e-12);
  EXPECT_LT((p.J.transpose() * p.r0 - Eigen::Vector2d(0.5, 0.5)).norm(), 1e-12);
}

TEST(SlidingWindowMarginalization, PosePlusJacobianMatchesNumeric) {
  const Quat q = Quat(rotationFromRollPitchYaw(0.3, -0.2, 1.1));
  double x[7] = {1, 2, 3, q.x(), q.y(), q.z(), q.w()};
  const auto J = posePlusJacobian(x);
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    double d[6] = {0, 0, 0, 0, 0, 0}, xp[7], xm[7];
    d[i] = h;
    posePlus(x, d, xp);
    d[i] = -h;
    posePlus(x, d, xm);
    for (int r = 0; r < 7; ++r)
      EXPECT_NEAR((xp[r] - xm[r]) / (2 * h), J(r, i), 1e-8) << r << "," << i;
  }
}

TEST(SlidingWindowMarginalization, PriorJacobianMatchesNumeric) {
  Rng rng(5);
  const Quat q0 = Quat(rotationFromRollPitchYaw(0.1, 0.2, -0.7));
  std::vector<double> pose0{0.5, -1, 2, q0.x(), q0.y(), q0.z(), q0.w()};
  std::vector<double> vec0{0.1, 0.2, 0.3};
  const Quat q = (q0 * Quat(expSO3(Vec3(0.05, -0.03, 0.02)))).normalized();
  double pose[7] = {0.6, -0.9, 2.1, q.x(), q.y(), q.z(), q.w()};
  double vec[3] = {0.15, 0.1, 0.35};
  const std::vector<PriorBlock> blocks{{pose, true, pose0}, {vec, false, vec0}};
  const LinearPrior prior{randomMatrix(rng, 9, 9), randomMatrix(rng, 9, 1)};
  const double* params[2] = {pose, vec};
  Eigen::Matrix<double, 9, 7, Eigen::RowMajor> J0;
  Eigen::Matrix<double, 9, 3, Eigen::RowMajor> J1;
  double* jacs[2] = {J0.data(), J1.data()};
  Eigen::VectorXd r(9);
  evaluatePrior(blocks, prior, params, r.data(), jacs);
  // the residual at x0 is r0
  const double* at0[2] = {pose0.data(), vec0.data()};
  Eigen::VectorXd r_at0(9);
  evaluatePrior(blocks, prior, at0, r_at0.data(), nullptr);
  EXPECT_LT((r_at0 - prior.r0).norm(), 1e-12);
  const double h = 1e-7;
  for (int b = 0; b < 2; ++b) {
    double* x = b == 0 ? pose : vec;
    const int n = b == 0 ? 7 : 3;
    for (int i = 0; i < n; ++i) {
      const double keep = x[i];
      Eigen::VectorXd rp(9), rm(9);
      x[i] = keep + h;
      evaluatePrior(blocks, prior, params, rp.data(), nullptr);
      x[i] = keep - h;
      evaluatePrior(blocks, prior, params, rm.data(), nullptr);
      x[i] = keep;
      const Eigen::VectorXd numeric = (rp - rm) / (2 * h);
      const Eigen::VectorXd analytic =
          b == 0 ? Eigen::VectorXd(J0.col(i)) : Eigen::VectorXd(J1.col(i));
      EXPECT_LT((numeric - analytic).norm(), 1e-6) << "block " << b << " entry " << i;
    }
  }
}

}  // namespace
}  // namespace clb::estimation::sliding_window
