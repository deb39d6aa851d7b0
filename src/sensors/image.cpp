#include "clbench/sensors/image.hpp"

#include <utility>

#include "clbench/core/error.hpp"

namespace clb::sensors {

StereoCapture::StereoCapture(StereoImages images)
    : left_(std::move(images.left)), right_(std::move(images.right)) {}

StereoCapture::StereoCapture(Image8 left, std::function<Image8()> make_right)
    : left_(std::move(left)), make_right_(std::move(make_right)) {
  CLB_CHECK(make_right_ != nullptr, "a stereo capture needs a way to make its right image");
}

const Image8& StereoCapture::right() const {
  if (!right_) {
    const TimeNs cpu0 = threadCpuTimeNs();
    right_ = make_right_();
    made_cpu_ns_ += threadCpuTimeNs() - cpu0;
    make_right_ = nullptr;  // what made it may go now
  }
  return *right_;
}

}  // namespace clb::sensors
