#pragma once
/// \file What a camera delivers: 8-bit grayscale images, a depth image, a stereo pair, and
/// the stereo capture an estimator reads. Sensor types, with no renderer behind them: the
/// renderer fills them, a recording is read into them, estimators read them.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "clbench/core/time.hpp"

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

/// One stereo capture as an estimator reads it: the left image, and the right one when it
/// is first asked for. A simulator renders the right image then, so a design that matches
/// the right image only for some frames (lazy stereo) pays for no other; a recording
/// reads it then. The bytes are the same whenever it is made. The thread CPU time spent
/// making it is recorded (`madeCpuNs`): it is the sensor's, not the reader's, and the
/// measured latency leaves it out. One reader at a time; `right()` must be asked for
/// while whatever makes it exists (during the episode, or in a frame observer).
class StereoCapture {
 public:
  /// Both images, made already (a test's, or a pair rendered at once).
  StereoCapture(StereoImages images);  // NOLINT: a made pair is a capture
  /// The left image, and what makes the right one on first use.
  StereoCapture(Image8 left, std::function<Image8()> make_right);

  const Image8& left() const { return left_; }
  /// Makes the right image on the first call.
  const Image8& right() const;
  /// True once the right image exists (made at construction or by right()).
  bool hasRight() const { return right_.has_value(); }
  /// ns, thread CPU time right() spent making the right image (0 when it came made).
  TimeNs madeCpuNs() const { return made_cpu_ns_; }

 private:
  Image8 left_;
  mutable std::optional<Image8> right_;
  mutable std::function<Image8()> make_right_;
  mutable TimeNs made_cpu_ns_ = 0;
};

}  // namespace clb::sensors
