#pragma once
/// \file The stereo ORB front end of the `orb` and `gf` designs (our own implementation
/// after the published ORB-SLAM2 stereo design, not that program): ORB features over an
/// image pyramid on both images, spread over a grid, matched along rectified rows with
/// sub-pixel refinement, giving each matched left feature its depth.
///
/// Frames: the left camera's optical frame (z forward, x right, y down); the right
/// camera is `baseline` along +x. Images must be rectified (the simulated rig is).
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"
#include "clbench/render/camera.hpp"
#include "clbench/render/renderer.hpp"

namespace clb::estimation::orb {

struct OrbStereoParams {
  int features = 1000;          ///< ORB features asked per image
  int levels = 8;               ///< pyramid levels
  double scale_factor = 1.2;    ///< pyramid scale between levels
  int fast_threshold = 12;      ///< FAST threshold (lower = more corners in low texture)
  int grid_cols = 16;           ///< grid for spreading features over the image
  int grid_rows = 10;
  int max_hamming = 64;         ///< largest descriptor distance of a stereo match
  double uniqueness_ratio = 0.8;  ///< best distance at most this times the runner-up (elsewhere on the row)
  double max_row_offset_px = 2.0;  ///< at level 0, scaled by the level's factor
  double min_disparity_px = 0.3;   ///< farther points are not triangulated (~130 m at 39.6 px m)
  double max_disparity_px = 120.0; ///< nearer than bf / 120 = 0.33 m is rejected
  int patch_radius = 7;         ///< patch half-size of the sub-pixel refinement (px)
  int refine_radius = 4;        ///< +- px searched around the descriptor match

  void visit(config::Visitor& v);
};

/// Features of one stereo frame, in the left image.
struct StereoFeatures {
  std::vector<cv::KeyPoint> keypoints;  ///< left keypoints, level-0 pixel coordinates
  cv::Mat descriptors;                  ///< one 32-byte ORB descriptor per row
  std::vector<float> right_x;           ///< px, matched x in the right image; < 0: no match
  std::vector<float> depth;             ///< m, optical z; < 0: no match
  int matched = 0;                      ///< features with a stereo match

  /// The 3-D point of feature i in the left camera frame; precondition depth[i] > 0.
  Vec3 point(std::size_t i, const render::CameraParams& camera) const;
};

/// Detects and matches; deterministic for the same images and parameters.
class OrbStereoExtractor {
 public:
  OrbStereoExtractor(const OrbStereoParams& params, const render::CameraParams& camera);
  /// Both steps below: left features, then their stereo matches.
  StereoFeatures extract(const render::Image8& left, const render::Image8& right) const;
  /// Left features only: keypoints and descriptors; right_x and depth all -1 (no match).
  StereoFeatures detectLeft(const render::Image8& left) const;
  /// Matches the left features of `f` along the rows of `right`, filling right_x, depth and
  /// matched. `left` must be the image `f` was detected on.
  void matchStereo(StereoFeatures& f, const render::Image8& left, const render::Image8& right) const;

 private:
  std::vector<cv::KeyPoint> detect(const cv::Mat& image, cv::Mat& descriptors) const;
  OrbStereoParams params_;
  render::CameraParams camera_;
};

}  // namespace clb::estimation::orb
