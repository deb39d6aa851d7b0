#pragma once
/// \file Good-feature selection for the `gf` design (our own implementation after the
/// good feature matching of Zhao & Vela, not their program): under a budget of k
/// matches, pick the map points whose projections carry the most information about the
/// camera pose, i.e. maximise logdet(H_prior + sum_i J_i^T J_i) over subsets of size k,
/// with J_i the whitened projection Jacobian of point i. The objective minus
/// logdet(H_prior) is monotone submodular, so the greedy choice is within (1 - 1/e) of
/// the best subset (Nemhauser et al. 1978); stochastic greedy (Mirzasoleiman et al. 2015)
/// evaluates only a random sample of (n / k) log(1 / epsilon) candidates per step and
/// is within (1 - 1/e - epsilon) in expectation.
///
/// Pose perturbation (the convention of every Jacobian here): delta = (rho, phi) in R^6,
/// translation first, in the camera's optical frame, acting on the left of T_c_w (maps
/// world to camera): T_c_w <- Exp(delta) T_c_w, so a camera-frame point moves as
/// p_c <- p_c + rho + phi x p_c to first order. This is the right perturbation of
/// T_w_c with the opposite sign (T_w_c <- T_w_c Exp(-delta)), which leaves J^T J
/// unchanged; the right perturbation of T_c_w differs by the SE(3) adjoint of T_c_w, whose
/// determinant is 1, so the log-determinants agree up to the prior's term.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::gf {

enum class Selection {
  kGreedy,            ///< the best remaining candidate at each step (lazy evaluation)
  kStochasticGreedy,  ///< evaluate a random sample of the remaining candidates at each step
};

struct GoodFeatureParams {
  int budget = 100;
  Selection selection = Selection::kStochasticGreedy;
  double stochastic_epsilon = 0.1;
  double pixel_sigma_px = 1.0;
  double prior_information = 1.0;

  void visit(config::Visitor& v);
};

/// The whitened Jacobian of one feature's pixel measurement w.r.t. the pose perturbation
/// (file comment): rows u_left, v_left and, with a stereo match, u_right.
struct FeatureJacobian {
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
  int rows = 2;  ///< 2 (monocular) or 3 (stereo); rows beyond are zero

  /// The feature's information J^T J (6 x 6).
  Mat6 information() const;
};

/// The Jacobian of the projection of camera-frame point `p_c` (optical frame, z > 0, m)
/// through `camera` (rectified pinhole, no distortion), divided by `pixel_sigma_px`.
/// `stereo`: adds the row of the right camera's u (the right camera is `baseline` along +x).
/// Throws InvalidArgument if p_c.z() <= 0 or pixel_sigma_px <= 0.
FeatureJacobian projectionJacobian(const Vec3& p_c, const sensors::CameraParams& camera,
                                   double pixel_sigma_px, bool stereo);

/// The chosen features.
struct SelectionResult {
  std::vector<std::size_t> selected;  ///< indices into the candidates, in the order picked
  double logdet = 0.0;                ///< logdet(prior + sum of the selected informations)
};

/// logdet(prior + sum over `subset` of the candidates' informations). `prior` must be
/// symmetric positive definite (CLB_CHECK).
double logDetInformation(const std::vector<FeatureJacobian>& candidates,
                         const std::vector<std::size_t>& subset, const Mat6& prior);

/// Selects min(budget, n) candidates maximising logDetInformation, greedily (every step
/// adds the candidate of largest gain, ties to the lowest index; evaluated lazily: a gain
/// from an earlier step bounds the current one, so only candidates that reach the top of
/// the bounds are re-evaluated) or stochastic-greedily (sample from `rng`; deterministic
/// for its state). Gains use the matrix determinant lemma on the Cholesky factor L of the
/// current information H:
/// logdet(H + J^T J) - logdet(H) = logdet(I + (L^-1 J^T)^T (L^-1 J^T)).
/// With budget >= n all candidates are returned in index order. `rng` may be null for
/// kGreedy. `prior`: symmetric positive definite.
SelectionResult selectGoodFeatures(const std::vector<FeatureJacobian>& candidates,
                                   const Mat6& prior, const GoodFeatureParams& params, Rng* rng);

/// The same with the isotropic prior params.prior_information * I.
SelectionResult selectGoodFeatures(const std::vector<FeatureJacobian>& candidates,
                                   const GoodFeatureParams& params, Rng* rng);

}  // namespace clb::estimation::gf
