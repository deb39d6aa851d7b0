#pragma once
/// \file The frame being tracked by the `orb` and `gf` SLAM core (orb_slam.hpp): its stereo
/// ORB features, a keypoint grid for the projection search, its pose and its matches to
/// map points. Tracking makes and tracks it, local mapping may turn it into a keyframe.
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/orb/map.hpp"
#include "clbench/estimation/orb/optimization.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::orb {

inline constexpr int kCellPx = 16;  ///< px, cell of the keypoint grid of the projection search

/// The frame being tracked: its features, a keypoint grid, and its matches.
struct Frame {
  std::vector<cv::KeyPoint> keypoints;
  std::vector<Descriptor> descriptors;
  std::vector<float> right_x, depth;
  bool has_stereo = false;
  cv::Mat matching_left;  ///< the left image the stereo match reads, until it has run
  int grid_cols = 0, grid_rows = 0;
  std::vector<std::vector<int>> grid;
  std::vector<int> match;  ///< map point per keypoint, -1: none
  std::vector<std::pair<int, int>>
      duplicates;  ///< (keypoint, map point) that lost the keypoint to another point
  SE3 T_c_w = SE3::Identity();
  TiltPrior tilt;       ///< from the predicted pose
  int inliers = 0;      ///< pose-only inliers
  int map_inliers = 0;  ///< of them map points (not temporary)
};

/// The frame of features `f` (its stereo part as `f` has it; has_stereo stays false), its
/// keypoints gridded over the `camera` image, no matches.
Frame makeFrame(const StereoFeatures& f, const sensors::CameraParams& camera);

}  // namespace clb::estimation::orb
