#pragma once
// Shared fixtures of the msckf tests: a stereo rig looking along the IMU's +x, a planar
// figure-eight path and a ring of landmarks seen from it.
#include <cmath>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/estimation/msckf/filter.hpp"
#include "common/motion_fixtures.hpp"

namespace clb::estimation::msckf::testing {

constexpr double kFocal = 360.0653;
constexpr double kBaseline = 0.11;
constexpr double kWidth = 752.0, kHeight = 480.0, kCx = 376.0, kCy = 240.0;

/// Left optical frame in the IMU frame: z forward (IMU +x), x right (-y), y down (-z).
inline SE3 leftCameraInImu() {
  Mat3 R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return makeSE3(R, Vec3(0.1, 0.05, 0.2));
}

inline StereoRig testRig() {
  const SE3 T_i_cl = leftCameraInImu();
  return StereoRig{T_i_cl, T_i_cl * makeSE3(Mat3::Identity(), Vec3(kBaseline, 0.0, 0.0))};
}

using clb::testing::FigureEight;

/// Landmarks on a ring of radius 6 m around the path, heights -1 to 2 m.
inline std::vector<Vec3> ringLandmarks(int count, std::uint64_t seed) {
  Rng rng = RandomStreams(seed).stream("landmarks");
  std::vector<Vec3> out;
  for (int i = 0; i < count; ++i) {
    const double angle = rng.uniform(-kPi, kPi);
    const double radius = rng.uniform(5.0, 7.0);
    out.emplace_back(radius * std::cos(angle), radius * std::sin(angle), rng.uniform(-1.0, 2.0));
  }
  return out;
}

inline bool inImage(const Vec3& p_c) {
  if (p_c.z() < 0.3) return false;
  const double u = kFocal * p_c.x() / p_c.z() + kCx, v = kFocal * p_c.y() / p_c.z() + kCy;
  return u >= 0.0 && u < kWidth && v >= 0.0 && v < kHeight;
}

/// The landmarks seen from the IMU pose T_w_i, with Gaussian pixel noise `sigma_px` from
/// `rng` (none when null); ids are landmark indices.
inline std::vector<FeatureMeasurement> observe(const std::vector<Vec3>& landmarks, const SE3& T_w_i,
                                               const StereoRig& rig, double sigma_px, Rng* rng) {
  const SE3 T_cl_w = (T_w_i * rig.T_i_cl).inverse(), T_cr_w = (T_w_i * rig.T_i_cr).inverse();
  const auto noisy = [&](const Vec3& p_c) {
    Vec2 z = p_c.head<2>() / p_c.z();
    if (rng != nullptr) {
      const double nx = rng->gaussian(), ny = rng->gaussian();
      z += (sigma_px / kFocal) * Vec2(nx, ny);
    }
    return z;
  };
  std::vector<FeatureMeasurement> out;
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const Vec3 p_l = T_cl_w * landmarks[i], p_r = T_cr_w * landmarks[i];
    if (!inImage(p_l)) continue;
    FeatureMeasurement f;
    f.id = static_cast<std::int64_t>(i);
    f.left = noisy(p_l);
    f.has_right = inImage(p_r);
    if (f.has_right) f.right = noisy(p_r);
    out.push_back(f);
  }
  return out;
}

}  // namespace clb::estimation::msckf::testing
