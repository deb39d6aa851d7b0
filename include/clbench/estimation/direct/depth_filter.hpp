#pragma once
/// \file Depth filters for features stereo does not fix: a Gaussian on the inverse depth
/// along the reference ray, updated by epipolar matches in later frames, with an outlier
/// test (a measurement more than 3 sigma off counts as an outlier instead).
#include <cstdint>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::direct {

struct Seed {
  std::int64_t keyframe = 0;  ///< the reference keyframe's id
  Vec2 px_ref;                ///< level-0 pixel in the reference keyframe
  double mu = 0.5;            ///< 1/m, mean inverse depth
  double sigma2 = 1.0;        ///< (1/m)^2, its variance
  int outliers = 0;
  int updates = 0;
};

/// A seed whose inverse depth spans [0, 2 * mean_inverse_depth].
Seed makeSeed(std::int64_t keyframe, const Vec2& px_ref, double mean_inverse_depth);

enum class SeedUpdate { kNoMatch, kInlier, kOutlier };

/// Searches the epipolar segment of `seed` (mean +- 2 sigma) in `cur0` by ZNCC of an 8x8
/// patch of `ref0` and fuses the triangulated inverse depth. T_cur_ref maps the reference
/// camera frame to the current one.
SeedUpdate updateSeed(Seed& seed, const sensors::CameraParams& camera, const cv::Mat& ref0,
                      const cv::Mat& cur0, const SE3& T_cur_ref, double min_zncc);

}  // namespace clb::estimation::direct
