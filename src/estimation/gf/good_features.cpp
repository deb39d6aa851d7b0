#include "clbench/estimation/gf/good_features.hpp"

#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Cholesky>

#include "clbench/core/error.hpp"

namespace clb::estimation::gf {

void GoodFeatureParams::visit(config::Visitor& v) {
  v.field("budget", budget, {.doc = "matches selected per frame", .rule = config::inRange(1, 100000)});
  v.choice("selection", selection, {{"greedy", Selection::kGreedy}, {"stochastic_greedy", Selection::kStochasticGreedy}},
           {.doc = "greedy: every candidate each step; stochastic_greedy: a random sample of (n/k) ln(1/epsilon)"});
  v.field("stochastic_epsilon", stochastic_epsilon,
          {.doc = "stochastic greedy's approximation slack", .rule = config::inRange(1e-6, 0.999)});
  v.field("pixel_sigma_px", pixel_sigma_px, {.unit = "px", .doc = "std dev of a feature's image position", .rule = config::positive()});
  v.field("prior_information", prior_information,
          {.unit = "1/m^2, 1/rad^2", .doc = "isotropic pose information before any feature", .rule = config::positive()});
}

Mat6 FeatureJacobian::information() const { return J.transpose() * J; }

FeatureJacobian projectionJacobian(const Vec3& p_c, const render::CameraParams& camera, double pixel_sigma_px,
                                   bool stereo) {
  if (!(p_c.z() > 0.0)) throw InvalidArgument(internal::concat("projectionJacobian: point behind the camera, z = ", p_c.z()));
  if (!(pixel_sigma_px > 0.0)) throw InvalidArgument(internal::concat("projectionJacobian: pixel sigma ", pixel_sigma_px));
  const double x = p_c.x(), y = p_c.y(), z = p_c.z(), iz = 1.0 / z;
  // d(pixel)/d(p_c), rows u, v, u_right (the right camera sees x - baseline)
  Eigen::Matrix<double, 3, 3> d_pixel = Eigen::Matrix<double, 3, 3>::Zero();
  d_pixel.row(0) << camera.fx() * iz, 0.0, -camera.fx() * x * iz * iz;
  d_pixel.row(1) << 0.0, camera.fy() * iz, -camera.fy() * y * iz * iz;
  if (stereo) d_pixel.row(2) << camera.fx() * iz, 0.0, -camera.fx() * (x - camera.baseline) * iz * iz;
  // d(p_c)/d(delta) = [I, -[p_c]x]
  Eigen::Matrix<double, 3, 6> d_point;
  d_point << Mat3::Identity(), -hat(p_c);
  FeatureJacobian out;
  out.J = d_pixel * d_point / pixel_sigma_px;
  out.rows = stereo ? 3 : 2;
  return out;
}

namespace {

Mat6 summedInformation(const std::vector<FeatureJacobian>& candidates, const std::vector<std::size_t>& subset,
                       const Mat6& prior) {
  Mat6 H = prior;
  for (std::size_t i : subset) H += candidates[i].information();
  return H;
}

double logDetOf(const Eigen::LLT<Mat6>& llt) {
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

Eigen::LLT<Mat6> factor(const Mat6& H) {
  Eigen::LLT<Mat6> llt(H);
  CLB_CHECK(llt.info() == Eigen::Success, "good features: information matrix not positive definite");
  return llt;
}

/// logdet(H + J^T J) - logdet(H) with H = L L^T: logdet(I + A^T A), A = L^-1 J^T. A zero
/// row of J adds a unit diagonal, so monocular features need no special case.
double gain(const Eigen::LLT<Mat6>& llt, const FeatureJacobian& f) {
  const Eigen::Matrix<double, 6, 3> A = llt.matrixL().solve(f.J.transpose());
  const Mat3 S = Mat3::Identity() + A.transpose() * A;
  const Eigen::LLT<Mat3> s(S);
  return 2.0 * s.matrixLLT().diagonal().array().log().sum();
}

}  // namespace

double logDetInformation(const std::vector<FeatureJacobian>& candidates, const std::vector<std::size_t>& subset,
                         const Mat6& prior) {
  return logDetOf(factor(summedInformation(candidates, subset, prior)));
}

SelectionResult selectGoodFeatures(const std::vector<FeatureJacobian>& candidates, const Mat6& prior,
                                   const GoodFeatureParams& params, Rng* rng) {
  const std::size_t n = candidates.size();
  const std::size_t k = static_cast<std::size_t>(std::max(params.budget, 0));
  SelectionResult out;
  std::vector<std::size_t> remaining(n);
  std::iota(remaining.begin(), remaining.end(), std::size_t{0});
  if (k >= n) {
    out.selected = remaining;
    out.logdet = logDetInformation(candidates, out.selected, prior);
    return out;
  }
  const bool stochastic = params.selection == Selection::kStochasticGreedy;
  CLB_CHECK(!stochastic || rng != nullptr, "stochastic greedy selection needs a generator");
  // Mirzasoleiman et al.: a sample of (n / k) ln(1 / epsilon) per step
  const std::size_t sample_size = stochastic ? static_cast<std::size_t>(std::ceil(
                                                   static_cast<double>(n) / static_cast<double>(k) *
                                                   std::log(1.0 / params.stochastic_epsilon)))
                                             : n;
  Mat6 H = prior;
  Eigen::LLT<Mat6> llt = factor(H);
  out.selected.reserve(k);
  while (out.selected.size() < k && !remaining.empty()) {
    const std::size_t m = std::min(std::max<std::size_t>(sample_size, 1), remaining.size());
    if (m < remaining.size()) {
      // partial Fisher-Yates: the first m entries become a uniform sample without replacement
      for (std::size_t j = 0; j < m; ++j) std::swap(remaining[j], remaining[j + rng->uniformIndex(remaining.size() - j)]);
    }
    std::size_t best_slot = remaining.size();
    double best_gain = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < m; ++j) {
      const double g = gain(llt, candidates[remaining[j]]);
      // ties to the lowest candidate index, whatever the sample order
      if (g > best_gain || (g == best_gain && best_slot < remaining.size() && remaining[j] < remaining[best_slot])) {
        best_gain = g;
        best_slot = j;
      }
    }
    if (best_slot == remaining.size()) break;  // only non-finite gains left
    const std::size_t chosen = remaining[best_slot];
    out.selected.push_back(chosen);
    // greedy keeps the rest in index order; the stochastic sample order does not matter
    if (stochastic) {
      remaining[best_slot] = remaining.back();
      remaining.pop_back();
    } else {
      remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(best_slot));
    }
    H += candidates[chosen].information();
    llt = factor(H);
  }
  out.logdet = logDetOf(llt);
  return out;
}

SelectionResult selectGoodFeatures(const std::vector<FeatureJacobian>& candidates, const GoodFeatureParams& params,
                                   Rng* rng) {
  return selectGoodFeatures(candidates, params.prior_information * Mat6::Identity(), params, rng);
}

}  // namespace clb::estimation::gf
