#include "clbench/estimation/gf/good_features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Cholesky>

#include "clbench/core/error.hpp"

namespace clb::estimation::gf {

void GoodFeatureParams::visit(config::Visitor& v) {
  v.field("budget", budget,
          {.doc = "matches selected per frame", .rule = config::inRange(1, 100000)});
  v.choice("selection", selection,
           {{"greedy", Selection::kGreedy}, {"stochastic_greedy", Selection::kStochasticGreedy}},
           {.doc = "greedy: every candidate each step; stochastic_greedy: a random sample of (n/k) "
                   "ln(1/epsilon)"});
  v.field("stochastic_epsilon", stochastic_epsilon,
          {.doc = "stochastic greedy's approximation slack", .rule = config::inRange(1e-6, 0.999)});
  v.field(
      "pixel_sigma_px", pixel_sigma_px,
      {.unit = "px", .doc = "std dev of a feature's image position", .rule = config::positive()});
  v.field("prior_information", prior_information,
          {.unit = "1/m^2, 1/rad^2",
           .doc = "isotropic pose information before any feature",
           .rule = config::positive()});
}

Mat6 FeatureJacobian::information() const { return J.transpose() * J; }

FeatureJacobian projectionJacobian(const Vec3& p_c, const sensors::CameraParams& camera,
                                   double pixel_sigma_px, bool stereo) {
  if (!(p_c.z() > 0.0))
    throw InvalidArgument(
        internal::concat("projectionJacobian: point behind the camera, z = ", p_c.z()));
  if (!(pixel_sigma_px > 0.0))
    throw InvalidArgument(internal::concat("projectionJacobian: pixel sigma ", pixel_sigma_px));
  const double x = p_c.x(), y = p_c.y(), z = p_c.z(), iz = 1.0 / z;
  // d(pixel)/d(p_c), rows u, v, u_right (the right camera sees x - baseline)
  Eigen::Matrix<double, 3, 3> d_pixel = Eigen::Matrix<double, 3, 3>::Zero();
  d_pixel.row(0) << camera.fx() * iz, 0.0, -camera.fx() * x * iz * iz;
  d_pixel.row(1) << 0.0, camera.fy() * iz, -camera.fy() * y * iz * iz;
  if (stereo)
    d_pixel.row(2) << camera.fx() * iz, 0.0, -camera.fx() * (x - camera.baseline) * iz * iz;
  // d(p_c)/d(delta) = [I, -[p_c]x]
  Eigen::Matrix<double, 3, 6> d_point;
  d_point << Mat3::Identity(), -hat(p_c);
  FeatureJacobian out;
  out.J = d_pixel * d_point / pixel_sigma_px;
  out.rows = stereo ? 3 : 2;
  return out;
}

namespace {

Mat6 summedInformation(const std::vector<FeatureJacobian>& candidates,
                       const std::vector<std::size_t>& subset, const Mat6& prior) {
  Mat6 H = prior;
  for (std::size_t i : subset) H += candidates[i].information();
  return H;
}

double logDetOf(const Eigen::LLT<Mat6>& llt) {
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

Eigen::LLT<Mat6> factor(const Mat6& H) {
  Eigen::LLT<Mat6> llt(H);
  CLB_CHECK(llt.info() == Eigen::Success,
            "good features: information matrix not positive definite");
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

double logDetInformation(const std::vector<FeatureJacobian>& candidates,
                         const std::vector<std::size_t>& subset, const Mat6& prior) {
  return logDetOf(factor(summedInformation(candidates, subset, prior)));
}

namespace {

/// The information H and its Cholesky factor as features are added.
class Information {
 public:
  explicit Information(const Mat6& prior) : H_(prior), llt_(factor(prior)) {}
  double gainOf(const FeatureJacobian& f) const {
    const double g = gain(llt_, f);
    return std::isfinite(g) ? g : -std::numeric_limits<double>::infinity();
  }
  void add(const FeatureJacobian& f) {
    H_ += f.information();
    llt_ = factor(H_);
  }
  double logdet() const { return logDetOf(llt_); }

 private:
  Mat6 H_;
  Eigen::LLT<Mat6> llt_;
};

/// Greedy with lazy evaluation (Minoux 1978): a candidate's gain only shrinks as features
/// are added (submodularity), so a gain computed at an earlier step bounds the current
/// one; the candidate on top of the bounds is re-evaluated, and taken once its gain is
/// current. Same picks as evaluating every candidate at every step, ties to the lowest
/// index (up to rounding of the gains).
std::vector<std::size_t> lazyGreedy(const std::vector<FeatureJacobian>& candidates, std::size_t k,
                                    Information& info) {
  struct Bound {
    double gain;
    std::size_t index;
    std::size_t step;  // the step the gain was computed at
  };
  // top of the heap: the largest gain, then the lowest index
  const auto below = [](const Bound& a, const Bound& b) {
    return a.gain < b.gain || (a.gain == b.gain && a.index > b.index);
  };
  std::vector<Bound> heap;
  heap.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i)
    heap.push_back({info.gainOf(candidates[i]), i, 0});
  std::make_heap(heap.begin(), heap.end(), below);
  std::vector<std::size_t> selected;
  while (selected.size() < k && !heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), below);
    Bound top = heap.back();
    heap.pop_back();
    const std::size_t step = selected.size();
    if (top.step == step) {
      if (!std::isfinite(top.gain)) break;  // only non-finite gains left
      selected.push_back(top.index);
      info.add(candidates[top.index]);
      continue;
    }
    top.gain = info.gainOf(candidates[top.index]);
    top.step = step;
    heap.push_back(top);
    std::push_heap(heap.begin(), heap.end(), below);
  }
  return selected;
}

/// Stochastic greedy (Mirzasoleiman et al. 2015): each step evaluates a uniform sample
/// of `sample_size` remaining candidates (partial Fisher-Yates) and takes the best.
std::vector<std::size_t> stochasticGreedy(const std::vector<FeatureJacobian>& candidates,
                                          std::size_t k, std::size_t sample_size, Information& info,
                                          Rng& rng) {
  std::vector<std::size_t> remaining(candidates.size());
  std::iota(remaining.begin(), remaining.end(), std::size_t{0});
  std::vector<std::size_t> selected;
  while (selected.size() < k && !remaining.empty()) {
    const std::size_t m = std::min(sample_size, remaining.size());
    for (std::size_t j = 0; j < m; ++j)
      std::swap(remaining[j], remaining[j + rng.uniformIndex(remaining.size() - j)]);
    std::size_t best = 0;
    double best_gain = info.gainOf(candidates[remaining[0]]);
    for (std::size_t j = 1; j < m; ++j) {
      const double g = info.gainOf(candidates[remaining[j]]);
      // ties to the lowest candidate index, whatever the sample order
      if (g > best_gain || (g == best_gain && remaining[j] < remaining[best])) {
        best_gain = g;
        best = j;
      }
    }
    if (!std::isfinite(best_gain)) break;  // only non-finite gains in the sample
    selected.push_back(remaining[best]);
    info.add(candidates[remaining[best]]);
    remaining[best] = remaining.back();
    remaining.pop_back();
  }
  return selected;
}

}  // namespace

SelectionResult selectGoodFeatures(const std::vector<FeatureJacobian>& candidates,
                                   const Mat6& prior, const GoodFeatureParams& params, Rng* rng) {
  const std::size_t n = candidates.size();
  const std::size_t k = static_cast<std::size_t>(std::max(params.budget, 0));
  SelectionResult out;
  if (k >= n) {
    out.selected.resize(n);
    std::iota(out.selected.begin(), out.selected.end(), std::size_t{0});
    out.logdet = logDetInformation(candidates, out.selected, prior);
    return out;
  }
  Information info(prior);
  if (params.selection == Selection::kGreedy) {
    out.selected = lazyGreedy(candidates, k, info);
  } else {
    CLB_CHECK(rng != nullptr, "stochastic greedy selection needs a generator");
    const double per_step =
        static_cast<double>(n) / static_cast<double>(k) * std::log(1.0 / params.stochastic_epsilon);
    out.selected = stochasticGreedy(
        candidates, k, std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(per_step))),
        info, *rng);
  }
  out.logdet = info.logdet();
  return out;
}

SelectionResult selectGoodFeatures(const std::vector<FeatureJacobian>& candidates,
                                   const GoodFeatureParams& params, Rng* rng) {
  return selectGoodFeatures(candidates, params.prior_information * Mat6::Identity(), params, rng);
}

}  // namespace clb::estimation::gf
