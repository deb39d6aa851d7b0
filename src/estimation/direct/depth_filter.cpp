#include "clbench/estimation/direct/depth_filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "clbench/estimation/direct/image_pyramid.hpp"

namespace clb::estimation::direct {

namespace {
constexpr int kP = 8;
constexpr float kH = kP / 2.0f - 0.5f;

Vec3 ray(const sensors::CameraParams& c, const Vec2& px) {
  return Vec3((px.x() - c.cx()) / c.fx(), (px.y() - c.cy()) / c.fy(), 1.0);
}

/// Depth along the reference ray f_ref whose point projects at `px_cur`; < 0 when the
/// rays are (nearly) parallel.
double triangulate(const sensors::CameraParams& c, const Vec3& f_ref, const Vec2& px_cur,
                   const SE3& T_cur_ref) {
  const Vec3 f_cur = ray(c, px_cur);
  Eigen::Matrix<double, 3, 2> A;
  A.col(0) = T_cur_ref.linear() * f_ref;
  A.col(1) = -f_cur;
  const Eigen::Matrix2d AtA = A.transpose() * A;
  if (std::abs(AtA.determinant()) < 1e-12) return -1.0;
  const Eigen::Vector2d d = AtA.inverse() * (A.transpose() * -T_cur_ref.translation());
  return d.x();
}
}  // namespace

Seed makeSeed(std::int64_t keyframe, const Vec2& px_ref, double mean_inverse_depth) {
  Seed s;
  s.keyframe = keyframe;
  s.px_ref = px_ref;
  s.mu = mean_inverse_depth;
  s.sigma2 =
      mean_inverse_depth * mean_inverse_depth;  // mean +- 2 sigma spans [0, 2 mean] and beyond
  return s;
}

SeedUpdate updateSeed(Seed& seed, const sensors::CameraParams& camera, const cv::Mat& ref0,
                      const cv::Mat& cur0, const SE3& T_cur_ref, double min_zncc) {
  const Vec3 f_ref = ray(camera, seed.px_ref);
  const double sigma = std::sqrt(seed.sigma2);
  const double rho_far = std::max(seed.mu - 2.0 * sigma, 0.02), rho_near = seed.mu + 2.0 * sigma;
  const Vec3 p_far = T_cur_ref * (f_ref / rho_far);
  Vec3 p_near = T_cur_ref * (f_ref / rho_near);
  if (p_far.z() < 0.1) return SeedUpdate::kNoMatch;
  if (p_near.z() < 0.1)
    p_near = p_far + (p_near - p_far) * ((p_far.z() - 0.1) / (p_far.z() - p_near.z()));
  const Vec2 a(camera.fx() * p_far.x() / p_far.z() + camera.cx(),
               camera.fy() * p_far.y() / p_far.z() + camera.cy());
  const Vec2 b(camera.fx() * p_near.x() / p_near.z() + camera.cx(),
               camera.fy() * p_near.y() / p_near.z() + camera.cy());
  const double length = (b - a).norm();
  if (!std::isfinite(length) || length < 1e-3) return SeedUpdate::kNoMatch;
  const int steps = std::min(static_cast<int>(std::ceil(length)), 150);
  // the reference patch, zero-mean, unit norm
  const float ru = static_cast<float>(seed.px_ref.x()), rv = static_cast<float>(seed.px_ref.y());
  if (!insideWithMargin(ref0, ru, rv, kH)) return SeedUpdate::kNoMatch;
  std::array<float, kP * kP> rp;
  float mean = 0.0f;
  for (int k = 0; k < kP * kP; ++k) {
    rp[static_cast<std::size_t>(k)] = sampleBilinear(ref0, ru + static_cast<float>(k % kP) - kH,
                                                     rv + static_cast<float>(k / kP) - kH);
    mean += rp[static_cast<std::size_t>(k)];
  }
  mean /= kP * kP;
  float norm = 0.0f;
  for (float& v : rp) {
    v -= mean;
    norm += v * v;
  }
  if (norm < kP * kP * 4.0f) return SeedUpdate::kNoMatch;
  double best = -2.0;
  Vec2 best_px = a;
  for (int i = 0; i <= steps; ++i) {
    const Vec2 px = a + (b - a) * (static_cast<double>(i) / steps);
    const float u = static_cast<float>(px.x()), v = static_cast<float>(px.y());
    if (!insideWithMargin(cur0, u, v, kH)) continue;
    float s = 0.0f, ss = 0.0f, sr = 0.0f;
    for (int k = 0; k < kP * kP; ++k) {
      const float c = sampleBilinear(cur0, u + static_cast<float>(k % kP) - kH,
                                     v + static_cast<float>(k / kP) - kH);
      s += c;
      ss += c * c;
      sr += c * rp[static_cast<std::size_t>(k)];
    }
    const float var = ss - s * s / (kP * kP);
    if (var < 1e-3f) continue;
    const double z = sr / std::sqrt(static_cast<double>(var) * norm);
    if (z > best) {
      best = z;
      best_px = px;
    }
  }
  if (best < min_zncc) return SeedUpdate::kNoMatch;
  const double depth = triangulate(camera, f_ref, best_px, T_cur_ref);
  // one pixel along the epipolar line gives the measurement's inverse-depth noise
  const double depth_plus = triangulate(camera, f_ref, best_px + (b - a) / length, T_cur_ref);
  if (depth <= 0.0 || depth_plus <= 0.0) return SeedUpdate::kNoMatch;
  const double rho = 1.0 / depth;
  const double tau2 = std::max(std::pow(rho - 1.0 / depth_plus, 2), 1e-8);
  ++seed.updates;
  if (std::abs(rho - seed.mu) > 3.0 * std::sqrt(seed.sigma2 + tau2)) {
    ++seed.outliers;
    return SeedUpdate::kOutlier;
  }
  const double s2 = seed.sigma2 * tau2 / (seed.sigma2 + tau2);
  seed.mu = s2 * (seed.mu / seed.sigma2 + rho / tau2);
  seed.sigma2 = s2;
  return SeedUpdate::kInlier;
}

}  // namespace clb::estimation::direct
