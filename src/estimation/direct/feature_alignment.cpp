#include "clbench/estimation/direct/feature_alignment.hpp"

#include <cmath>

namespace clb::estimation::direct {

namespace {
Vec3 backProject(const sensors::CameraParams& c, const Vec2& px, double depth) {
  return Vec3((px.x() - c.cx()) / c.fx() * depth, (px.y() - c.cy()) / c.fy() * depth, depth);
}
Vec2 project(const sensors::CameraParams& c, const Vec3& p) {
  return Vec2(c.fx() * p.x() / p.z() + c.cx(), c.fy() * p.y() / p.z() + c.cy());
}
}  // namespace

Mat2 affineWarp(const sensors::CameraParams& camera, const Vec2& px_ref, double depth_ref,
                const SE3& T_cur_ref) {
  constexpr double kH = kFeaturePatch / 2.0;
  const Vec2 c = project(camera, T_cur_ref * backProject(camera, px_ref, depth_ref));
  const Vec2 du =
      project(camera, T_cur_ref * backProject(camera, px_ref + Vec2(kH, 0.0), depth_ref));
  const Vec2 dv =
      project(camera, T_cur_ref * backProject(camera, px_ref + Vec2(0.0, kH), depth_ref));
  Mat2 A;
  A.col(0) = (du - c) / kH;
  A.col(1) = (dv - c) / kH;
  return A;
}

int searchLevel(const Mat2& A_cur_ref, int levels) {
  double d = A_cur_ref.determinant();
  int level = 0;
  while (d > 3.0 && level + 1 < levels) {
    d *= 0.25;
    ++level;
  }
  return level;
}

bool warpPatch(const cv::Mat& ref0, const Vec2& px_ref, const Mat2& A_cur_ref, int level,
               BorderedPatch& out) {
  if (!std::isfinite(A_cur_ref.determinant()) || std::abs(A_cur_ref.determinant()) < 1e-3)
    return false;
  const Mat2 A_ref_cur = A_cur_ref.inverse() * static_cast<double>(1 << level);
  constexpr double kH = kBorderedPatch / 2.0 - 0.5;  // offsets -4.5 .. 4.5 around the centre
  // the corners bound the sampled area
  const double reach = (A_ref_cur.cwiseAbs() * Vec2(kH, kH)).maxCoeff();
  if (!insideWithMargin(ref0, static_cast<float>(px_ref.x()), static_cast<float>(px_ref.y()),
                        static_cast<float>(reach))) {
    return false;
  }
  std::size_t k = 0;
  for (int y = 0; y < kBorderedPatch; ++y) {
    for (int x = 0; x < kBorderedPatch; ++x) {
      const Vec2 p = px_ref + A_ref_cur * Vec2(x - kH, y - kH);
      out[k++] = sampleBilinear(ref0, static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
  }
  return true;
}

bool align2D(const cv::Mat& cur, const BorderedPatch& patch, int iterations, Vec2& px) {
  constexpr int kB = kBorderedPatch;
  constexpr double kH = kFeaturePatch / 2.0 - 0.5;  // offsets -3.5 .. 3.5
  // template gradients and the Hessian of (dx, dy, bias), once
  std::array<Eigen::Vector3d, kFeaturePatch * kFeaturePatch> J;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int y = 0; y < kFeaturePatch; ++y) {
    for (int x = 0; x < kFeaturePatch; ++x) {
      const int c = (y + 1) * kB + x + 1;
      const auto at = [&](int i) {
        return static_cast<double>(patch[static_cast<std::size_t>(i)]);
      };
      const Eigen::Vector3d j(0.5 * (at(c + 1) - at(c - 1)), 0.5 * (at(c + kB) - at(c - kB)), 1.0);
      J[static_cast<std::size_t>(y * kFeaturePatch + x)] = j;
      H += j * j.transpose();
    }
  }
  if (H.determinant() < 1e-6) return false;
  const Eigen::Matrix3d H_inv = H.inverse();
  double bias = 0.0;
  for (int it = 0; it < iterations; ++it) {
    const float u = static_cast<float>(px.x()), v = static_cast<float>(px.y());
    if (!std::isfinite(u) || !std::isfinite(v) ||
        !insideWithMargin(cur, u, v, static_cast<float>(kH + 1.0)))
      return false;
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int y = 0; y < kFeaturePatch; ++y) {
      for (int x = 0; x < kFeaturePatch; ++x) {
        const double i_cur =
            sampleBilinear(cur, u + static_cast<float>(x - kH), v + static_cast<float>(y - kH));
        const double e = i_cur - patch[static_cast<std::size_t>((y + 1) * kB + x + 1)] - bias;
        b += J[static_cast<std::size_t>(y * kFeaturePatch + x)] * e;
      }
    }
    const Eigen::Vector3d step = H_inv * b;
    px -= step.head<2>();
    bias += step.z();
    if (step.head<2>().squaredNorm() < 1e-3) return true;
  }
  return false;
}

}  // namespace clb::estimation::direct
