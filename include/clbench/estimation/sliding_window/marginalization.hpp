#pragma once
/// \file The Gaussian marginalization behind the sliding window's prior.
///
/// The factors that touch what leaves the window are linearized at the current estimate,
/// in tangent coordinates: each contributes A^T A to the information H and A^T e to the
/// gradient g (e its residual, A its Jacobian). Ordering the tangent vector as (kept,
/// dropped), the Schur complement gives the information of the kept part alone,
///   H* = H_kk - H_kd H_dd^-1 H_dk,   g* = g_k - H_kd H_dd^-1 g_d,
/// and the prior is the residual r(dx) = r0 + J dx with J^T J = H*, J^T r0 = g*.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace clb::estimation::sliding_window {

/// A linear prior on a tangent vector dx: cost 1/2 |r0 + J dx|^2.
struct LinearPrior {
  Eigen::MatrixXd J;   ///< rows x dim
  Eigen::VectorXd r0;  ///< rows
};

/// Marginalizes the trailing `H.rows() - kept` entries out of the quadratic
/// 1/2 dx^T H dx + g^T dx. The last `diagonal` of them must have a diagonal information
/// block (landmarks, coupled only through poses): they are eliminated first, entry by
/// entry. Eigenvalues below `eps` (relative to the largest) are treated as zero (the
/// prior then has fewer rows than `kept`). Preconditions: H symmetric positive
/// semi-definite, 0 < kept <= H.rows() - diagonal.
LinearPrior marginalize(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, int kept,
                        int diagonal = 0, double eps = 1e-10);

// ------------------------------------------------------------ parameter blocks
// A pose block is 7 doubles (p_w xyz, q_w_i xyzw: Eigen's coefficient order) on
// R^3 x SO(3) with the right perturbation q Exp(dtheta) (tangent dp, dtheta); a
// speed-bias block is 9 doubles (v_w, b_a, b_g); a landmark one inverse depth.
inline constexpr int kPoseSize = 7, kPoseTangent = 6, kSpeedBiasSize = 9;

/// d vec(a * b) / d b for quaternions in (x, y, z, w) coefficient order (3 x 4).
Eigen::Matrix<double, 3, 4> quaternionLeftProductVec(const Eigen::Quaternion<double>& a);
/// x [+] delta for a pose block.
void posePlus(const double* x, const double* delta, double* x_plus_delta);
/// d (x [+] delta) / d delta at delta = 0, 7 x 6, row-major.
Eigen::Matrix<double, 7, 6, Eigen::RowMajor> posePlusJacobian(const double* x);

/// A parameter block a prior refers to: its address, whether it is a pose, and the
/// linearization point x0.
struct PriorBlock {
  double* address = nullptr;
  bool pose = false;
  std::vector<double> x0;
  int ambient() const { return static_cast<int>(x0.size()); }
  int tangent() const { return pose ? kPoseTangent : ambient(); }
};

/// The tangent difference x - x0 of one block (pose: dp, 2 vec(q0^-1 q) taken with a
/// positive real part).
Eigen::VectorXd tangentDifference(const PriorBlock& b, const double* x);

/// Evaluates the prior r = r0 + J (x - x0) at `parameters` (one pointer per block) into
/// `residuals` (prior.r0.size()); `jacobians` as Ceres has them: null, or per block null
/// or a row-major rows x ambient array, filled analytically.
void evaluatePrior(const std::vector<PriorBlock>& blocks, const LinearPrior& prior,
                   double const* const* parameters, double* residuals, double** jacobians);

}  // namespace clb::estimation::sliding_window
