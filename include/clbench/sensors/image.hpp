#pragma once
/// \file What a camera delivers: 8-bit grayscale images, a depth image, a stereo pair.
/// Sensor types, with no renderer behind them: the renderer fills them, a recording is read
/// into them, estimators read them.
#include <cstdint>
#include <vector>

namespace clb::sensors {

/// An 8-bit grayscale image, row-major.
struct Image8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

/// A depth image: optical-axis depth z in metres per pixel, row-major; 0 where the ray
/// hit nothing within [clip_near, clip_far].
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> z;
};

/// One stereo capture.
struct StereoImages {
  Image8 left;
  Image8 right;
  DepthImage depth;  ///< of the left camera; empty unless asked for
};

}  // namespace clb::sensors
