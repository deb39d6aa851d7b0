#include "clbench/render/image_io.hpp"

#include <algorithm>
#include <cmath>

#include "clbench/core/error.hpp"
#include "clbench/core/image_codec.hpp"
#include "clbench/core/random.hpp"

namespace clb::render {

std::string encodePng(const sensors::Image8& image) {
  return clb::encodePng(
      PixelView{.data = image.pixels.data(), .width = image.width, .height = image.height});
}

std::string encodeDepthPng16(const sensors::DepthImage& depth) {
  std::vector<std::uint16_t> mm(depth.z.size());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    mm[i] = static_cast<std::uint16_t>(std::clamp(std::lround(depth.z[i] * 1000.0f), 0L, 65535L));
  }
  return clb::encodePng(
      PixelView{.data = mm.data(), .width = depth.width, .height = depth.height, .bit_depth = 16});
}

std::uint64_t imageHash(const sensors::Image8& image) {
  std::string bytes = std::to_string(image.width) + "x" + std::to_string(image.height) + ":";
  bytes.append(reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size());
  return stableHash(bytes);
}

}  // namespace clb::render
