#include "clbench/estimation/direct/image_pyramid.hpp"

#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"

namespace clb::estimation::direct {

namespace {
/// A private buffer of the given size: reuses `m` unless another Mat shares it.
void ensureOwned(cv::Mat& m, int rows, int cols) {
  if (m.rows != rows || m.cols != cols || m.type() != CV_8UC1 ||
      (m.u != nullptr && m.u->refcount > 1)) {
    m = cv::Mat(rows, cols, CV_8UC1);
  }
}
}  // namespace

void buildPyramid(const sensors::Image8& image, int levels, Pyramid& out) {
  CLB_CHECK(levels >= 1, "a pyramid needs at least one level");
  CLB_CHECK(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) ==
                image.pixels.size(),
            "image size does not match its pixels");
  out.levels.resize(static_cast<std::size_t>(levels));
  ensureOwned(out.levels[0], image.height, image.width);
  std::copy(image.pixels.begin(), image.pixels.end(), out.levels[0].ptr<std::uint8_t>(0));
  for (std::size_t l = 1; l < out.levels.size(); ++l) {
    const cv::Mat& prev = out.levels[l - 1];
    ensureOwned(out.levels[l], (prev.rows + 1) / 2, (prev.cols + 1) / 2);
    cv::pyrDown(prev, out.levels[l], out.levels[l].size());
  }
}

Pyramid clonePyramid(const Pyramid& p) {
  Pyramid out;
  for (const cv::Mat& m : p.levels) out.levels.push_back(m.clone());
  return out;
}

}  // namespace clb::estimation::direct
