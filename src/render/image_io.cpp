#include "clbench/render/image_io.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/random.hpp"

namespace clb::render {

namespace {
std::string encode(const cv::Mat& mat) {
  std::vector<std::uint8_t> bytes;
  CLB_CHECK(cv::imencode(".png", mat, bytes), "PNG encoding failed");
  return {bytes.begin(), bytes.end()};
}
}  // namespace

std::string encodePng(const Image8& image) {
  const cv::Mat mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  return encode(mat);
}

std::string encodeDepthPng16(const DepthImage& depth) {
  cv::Mat mat(depth.height, depth.width, CV_16UC1);
  for (int y = 0; y < depth.height; ++y) {
    auto* row = mat.ptr<std::uint16_t>(y);
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.z[static_cast<std::size_t>(y) * static_cast<std::size_t>(depth.width) + static_cast<std::size_t>(x)];
      row[x] = static_cast<std::uint16_t>(std::clamp(std::lround(z * 1000.0f), 0L, 65535L));
    }
  }
  return encode(mat);
}

std::uint64_t imageHash(const Image8& image) {
  std::string bytes = std::to_string(image.width) + "x" + std::to_string(image.height) + ":";
  bytes.append(reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size());
  return stableHash(bytes);
}

}  // namespace clb::render
