#pragma once
/// \file The stereo ORB front end of the `orb` and `gf` designs (our own implementation
/// after the published ORB-SLAM2 stereo design, not that program): ORB features over an
/// image pyramid on the left image, spread over a grid; each left feature's patch searched
/// along the right image's rectified row, with sub-pixel refinement and a depth-edge test,
/// gives it its depth (the right image has no ORB features).
///
/// Frames: the left camera's optical frame (z forward, x right, y down); the right
/// camera is `baseline` along +x. Images must be rectified (the simulated rig is).
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"

namespace clb::estimation::orb {

/// Features of one stereo frame, in the left image.
struct StereoFeatures {
  std::vector<cv::KeyPoint> keypoints;  ///< left keypoints, level-0 pixel coordinates
  cv::Mat descriptors;                  ///< one 32-byte ORB descriptor per row
  std::vector<float> right_x;           ///< px, matched x in the right image; < 0: no match
  std::vector<float> depth;             ///< m, optical z; < 0: no match
  int matched = 0;                      ///< features with a stereo match
  cv::Mat
      matching_left;  ///< the left image as the stereo match reads it (blurred), from detectLeft

  /// The 3-D point of feature i in the left camera frame; precondition depth[i] > 0.
  Vec3 point(std::size_t i, const sensors::CameraParams& camera) const;
};

/// The level-0 pixel position of a keypoint OpenCV's ORB found on pyramid level
/// `kp.octave` of an `image`-sized picture: its reported position corrected for the
/// rounding of the level's size (see the definition). Level 0 is returned as it is.
cv::Point2f levelZeroPosition(const cv::KeyPoint& kp, const cv::Size& image, double scale_factor);

/// Detects and matches; deterministic for the same images and parameters.
class OrbStereoExtractor {
 public:
  OrbStereoExtractor(const OrbStereoParams& params, const sensors::CameraParams& camera);
  /// Both steps below: left features, then their stereo matches.
  StereoFeatures extract(const sensors::Image8& left, const sensors::Image8& right) const;
  /// Left features only: keypoints, descriptors and the left image the match reads;
  /// right_x and depth all -1 (no match).
  StereoFeatures detectLeft(const sensors::Image8& left) const;
  /// Matches the left features of `f` (from detectLeft, with its `matching_left`) along
  /// the rows of `right` (each left patch searched over the disparity range), filling
  /// right_x, depth and matched.
  void matchStereo(StereoFeatures& f, const sensors::Image8& right) const;

 private:
  std::vector<cv::KeyPoint> detect(const cv::Mat& image, cv::Mat& descriptors) const;
  /// The image as stereo matching sees it (blurred; a copy of its own either way).
  cv::Mat prepared(const sensors::Image8& image) const;
  /// As corners and descriptors see the `prepared` image (equalized, or the same).
  cv::Mat detectionImage(const cv::Mat& prepared) const;
  OrbStereoParams params_;
  sensors::CameraParams camera_;
};

}  // namespace clb::estimation::orb
