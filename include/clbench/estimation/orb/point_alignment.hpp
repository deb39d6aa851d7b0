#pragma once
/// \file Place recognition of the `orb` and `gf` SLAM core (orb_slam.hpp), shared by
/// relocalization and loop closing: stereo keypoints matched by descriptor to a set of map
/// points, aligned by RANSAC over 3-point rigid alignments and refined by pose-only
/// optimization. Its random draws are the core's only ones.
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/map.hpp"
#include "clbench/estimation/orb/optimization.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::orb {

/// The outcome of PointAligner::alignToPoints: the pose, the matches and the counts.
struct PointAlignment {
  bool ok = false;  ///< min_inliers met at every step
  SE3 T_c_w = SE3::Identity();
  std::vector<int> keypoint, point;  ///< the matches
  int ransac_inliers = 0;            ///< of the best 3-point alignment
  std::vector<bool> inlier;          ///< per match, after pose-only optimization
  int inliers = 0;
};

class PointAligner {
 public:
  /// Keeps references to `map`, `params` and `camera`, which must outlive it; `rng` draws
  /// the RANSAC samples.
  PointAligner(const Map& map, const OrbParams& params, const sensors::CameraParams& camera,
               Rng rng);
  PointAligner(const PointAligner&) = delete;
  PointAligner& operator=(const PointAligner&) = delete;

  /// Stereo keypoints matched by descriptor to map points `points` (radius_px > 0: only
  /// keypoints within radius_px of the point's projection from T_c_w0, with the projection
  /// search's distance and ratio; else all, with relocalization's), aligned by RANSAC over
  /// 3-point rigid alignments and refined by pose-only optimization (with `tilt`); not ok
  /// with fewer than `min_inliers` at any step (the counts so far stay, for diagnostics).
  PointAlignment alignToPoints(const std::vector<cv::KeyPoint>& keypoints,
                               const std::vector<Descriptor>& descriptors,
                               const std::vector<float>& depth, const std::vector<float>& right_x,
                               const std::vector<int>& points, const TiltPrior& tilt,
                               const SE3& T_c_w0, int min_inliers, double radius_px);

 private:
  const Map& map_;
  const OrbParams& params_;
  const sensors::CameraParams& camera_;
  Rng rng_;
};

}  // namespace clb::estimation::orb
