#include "clbench/estimation/direct/sparse_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace clb::estimation::direct {

Mat26 projectionJacobian(const Vec3& p, double fx, double fy) {
  const double iz = 1.0 / p.z(), x = p.x() * iz, y = p.y() * iz;
  Eigen::Matrix<double, 2, 3> d_pi;
  d_pi << fx * iz, 0.0, -fx * x * iz, 0.0, fy * iz, -fy * y * iz;
  Eigen::Matrix<double, 3, 6> d_p;
  d_p << Mat3::Identity(), -hat(p);
  return d_pi * d_p;
}

Row6 photometricJacobian(const Vec2& grad, const Vec3& p, double fx, double fy, int level) {
  const double s = 1.0 / static_cast<double>(1 << level);
  return s * grad.transpose() * projectionJacobian(p, fx, fy);
}

AlignmentResult SparseAligner::align(const Pyramid& ref, const Pyramid& cur,
                                     const std::vector<AlignmentPoint>& points,
                                     const SparseAlignmentOptions& options, SE3& T_cur_ref) {
  AlignmentResult result;
  const int top = std::min(options.max_level, std::min(ref.size(), cur.size()) - 1);
  result.converged = true;
  for (int level = top; level >= options.min_level; --level) {
    const std::size_t l = static_cast<std::size_t>(level);
    const int used =
        alignLevel(ref.levels[l], cur.levels[l], level, points, options, T_cur_ref, result.rms);
    if (used == 0) {
      result.converged = false;
      break;
    }
    result.patches = used;
  }
  return result;
}

int SparseAligner::alignLevel(const cv::Mat& ref, const cv::Mat& cur, int level,
                              const std::vector<AlignmentPoint>& points,
                              const SparseAlignmentOptions& options, SE3& T_cur_ref, double& rms) {
  constexpr int kN = kPatch * kPatch;
  constexpr float kHalf = kPatch / 2;
  const float scale = 1.0f / static_cast<float>(1 << level);
  const double fx = camera_.fx(), fy = camera_.fy(), cx = camera_.cx(), cy = camera_.cy();
  // ---- reference patches and their Jacobians, once per level
  ref_values_.clear();
  jacobians_.clear();
  used_.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const float u = static_cast<float>(points[i].px_ref.x()) * scale,
                v = static_cast<float>(points[i].px_ref.y()) * scale;
    if (!insideWithMargin(ref, u, v, kHalf + 1.0f) || points[i].p_ref.z() <= 0.0) continue;
    used_.push_back(static_cast<int>(i));
    const Mat26 J_pi = projectionJacobian(points[i].p_ref, fx, fy) * static_cast<double>(scale);
    for (int dy = 0; dy < kPatch; ++dy) {
      for (int dx = 0; dx < kPatch; ++dx) {
        const float x = u + static_cast<float>(dx) - kHalf + 0.5f,
                    y = v + static_cast<float>(dy) - kHalf + 0.5f;
        ref_values_.push_back(sampleBilinear(ref, x, y));
        const Vec2 g(0.5 * (sampleBilinear(ref, x + 1.0f, y) - sampleBilinear(ref, x - 1.0f, y)),
                     0.5 * (sampleBilinear(ref, x, y + 1.0f) - sampleBilinear(ref, x, y - 1.0f)));
        jacobians_.push_back(g.transpose() * J_pi);
      }
    }
  }
  if (static_cast<int>(used_.size()) < options.min_patches) return 0;
  residuals_.resize(ref_values_.size());

  double last_cost = std::numeric_limits<double>::infinity();
  SE3 last_T = T_cur_ref;
  int used_patches = 0;
  for (int it = 0; it < options.iterations; ++it) {
    // ---- residuals at the current warp; NaN marks a pixel outside the image
    int valid = 0;
    for (std::size_t k = 0; k < used_.size(); ++k) {
      const Vec3 p = T_cur_ref * points[static_cast<std::size_t>(used_[k])].p_ref;
      float* r = &residuals_[k * kN];
      const float u = p.z() > 1e-3 ? static_cast<float>((fx * p.x() / p.z() + cx)) * scale : -1e9f;
      const float v = p.z() > 1e-3 ? static_cast<float>((fy * p.y() / p.z() + cy)) * scale : -1e9f;
      if (!insideWithMargin(cur, u, v, kHalf)) {
        std::fill(r, r + kN, std::numeric_limits<float>::quiet_NaN());
        continue;
      }
      ++valid;
      for (int j = 0; j < kN; ++j) {
        const float x = u + static_cast<float>(j % kPatch) - kHalf + 0.5f,
                    y = v + static_cast<float>(j / kPatch) - kHalf + 0.5f;
        r[j] = sampleBilinear(cur, x, y) - ref_values_[k * kN + static_cast<std::size_t>(j)];
      }
    }
    if (valid < options.min_patches) return 0;
    // ---- robust scale (MAD at the level's first iteration, then fixed so that costs
    // compare) and Huber weights
    if (it == 0) {
      abs_sorted_.clear();
      for (const float r : residuals_) {
        if (!std::isnan(r)) abs_sorted_.push_back(std::abs(r));
      }
      const auto mid = abs_sorted_.begin() + static_cast<std::ptrdiff_t>(abs_sorted_.size() / 2);
      std::nth_element(abs_sorted_.begin(), mid, abs_sorted_.end());
      huber_ = options.huber_k * std::max(1.4826 * static_cast<double>(*mid), 1.0);
    }
    const double k = huber_;
    Mat6 H = Mat6::Zero();
    Vec6 b = Vec6::Zero();
    double cost = 0.0;
    for (std::size_t j = 0; j < residuals_.size(); ++j) {
      const double r = residuals_[j];
      if (std::isnan(r)) continue;
      const double a = std::abs(r);
      const double w = a <= k ? 1.0 : k / a;
      cost += a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
      H.noalias() += w * jacobians_[j].transpose() * jacobians_[j];
      b.noalias() += w * jacobians_[j].transpose() * r;
    }
    if (options.has_prior) {
      // Log(prior^-1 T Exp(-xi)) ~ r - xi: the same normal equations as the photometric terms
      const double s2 = std::pow(huber_ / options.huber_k, 2);
      Vec6 info;
      info << Vec3::Constant(s2 / (options.prior_sigma_p * options.prior_sigma_p)),
          Vec3::Constant(s2 / (options.prior_sigma_q * options.prior_sigma_q));
      const Vec6 r = logSE3(options.prior_T_cur_ref.inverse() * T_cur_ref);
      H.diagonal() += info;
      b += info.cwiseProduct(r);
      cost += 0.5 * r.dot(info.cwiseProduct(r));
    }
    cost /= static_cast<double>(valid);
    if (cost > last_cost) {  // the last step made it worse: undo it and stop
      T_cur_ref = last_T;
      break;
    }
    last_cost = cost;
    last_T = T_cur_ref;
    used_patches = valid;
    rms = std::sqrt(2.0 * cost / kN);
    const Vec6 xi = H.ldlt().solve(b);
    if (!xi.allFinite()) break;
    T_cur_ref = T_cur_ref * expSE3(-xi);
    if (xi.norm() < 1e-7) break;
  }
  return used_patches;
}

}  // namespace clb::estimation::direct
