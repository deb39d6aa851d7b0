#pragma once
/// \file New features of a keyframe: corners of the left image, one per free grid cell,
/// and their depth by matching along the same row of the right image (rectified rig).
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/core/geometry.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::direct {

struct StereoOptions {
  int cell_px = 24;               ///< px, grid cell at level 0
  double min_corner_score = 1.0;  ///< least min-eigenvalue score ((gray levels / px)^2)
  double min_zncc = 0.8;
  double min_disparity_px = 1.0;
  double max_disparity_px = 110.0;
};

/// One detected feature: level-0 pixel, and its stereo depth (optical z, m) or -1.
struct StereoFeature {
  Vec2 px;
  double depth = -1.0;
};

/// Keeps its buffers between calls.
class StereoDetector {
 public:
  StereoDetector(const sensors::CameraParams& camera, const StereoOptions& options);

  /// Corners of `left1` (the left image at pyramid level 1) in cells not marked in
  /// `occupied` (row-major cells of `cell_px` at level 0), matched in the right image
  /// (`right0`, `right1`: levels 0 and 1). Deterministic.
  std::vector<StereoFeature> detect(const cv::Mat& left0, const cv::Mat& left1,
                                    const cv::Mat& right0, const cv::Mat& right1,
                                    const std::vector<bool>& occupied);

  int gridCols() const { return cols_; }
  int gridRows() const { return rows_; }

  /// The stereo depth of level-0 pixel (x, y), or -1: ZNCC along the row over the whole
  /// disparity range on level 1 (with a uniqueness test), refined on level 0 to sub-pixel.
  double matchRow(const cv::Mat& left0, const cv::Mat& right0, const cv::Mat& left1,
                  const cv::Mat& right1, int x, int y) const;

 private:
  sensors::CameraParams camera_;
  StereoOptions options_;
  int cols_ = 0, rows_ = 0;
  cv::Mat score_;
  mutable std::vector<double> zncc_;  // per disparity, reused
};

}  // namespace clb::estimation::direct
