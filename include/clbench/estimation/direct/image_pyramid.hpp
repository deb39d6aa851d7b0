#pragma once
/// \file Image pyramids and bilinear sampling for the `direct` estimator.
///
/// Level l has pixel (x, y) at level-0 pixel (2^l x, 2^l y) (cv::pyrDown's sampling);
/// pixel centres are at integer coordinates.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "clbench/sensors/image.hpp"

namespace clb::estimation::direct {

struct Pyramid {
  std::vector<cv::Mat> levels;  ///< CV_8UC1, level 0 full resolution
  int size() const { return static_cast<int>(levels.size()); }
};

/// Fills `out` with `levels` levels of `image`, reusing its buffers when the sizes match
/// (a buffer shared with another Mat is replaced, never written through).
void buildPyramid(const sensors::Image8& image, int levels, Pyramid& out);

/// A deep copy (keyframes keep theirs while the frame buffers are reused).
Pyramid clonePyramid(const Pyramid& p);

/// Bilinear intensity at (x, y); precondition 0 <= x < cols - 1, 0 <= y < rows - 1.
inline float sampleBilinear(const cv::Mat& img, float x, float y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const float ax = x - static_cast<float>(ix), ay = y - static_cast<float>(iy);
  const std::uint8_t* p = img.ptr<std::uint8_t>(iy) + ix;
  const std::size_t stride = img.step[0];
  return (1.0f - ay) * ((1.0f - ax) * p[0] + ax * p[1]) +
         ay * ((1.0f - ax) * p[stride] + ax * p[stride + 1]);
}

/// True when the square [x - r, x + r] x [y - r, y + r] leaves a one-pixel margin in `img`.
inline bool insideWithMargin(const cv::Mat& img, float x, float y, float r) {
  return x - r >= 1.0f && y - r >= 1.0f && x + r < static_cast<float>(img.cols - 2) &&
         y + r < static_cast<float>(img.rows - 2);
}

}  // namespace clb::estimation::direct
