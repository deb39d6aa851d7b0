#include "clbench/estimation/orb/frame.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace clb::estimation::orb {

namespace {

Descriptor toDescriptor(const cv::Mat& m, int row) {
  Descriptor d{};
  std::memcpy(d.data(), m.ptr<std::uint8_t>(row), sizeof(Descriptor));
  return d;
}

}  // namespace

Frame makeFrame(const StereoFeatures& f, const sensors::CameraParams& camera) {
  Frame fr;
  fr.keypoints = f.keypoints;
  fr.descriptors.reserve(f.keypoints.size());
  for (int i = 0; i < static_cast<int>(f.keypoints.size()); ++i)
    fr.descriptors.push_back(toDescriptor(f.descriptors, i));
  fr.right_x = f.right_x;
  fr.depth = f.depth;
  fr.matching_left = f.matching_left;
  fr.grid_cols = (camera.width + kCellPx - 1) / kCellPx;
  fr.grid_rows = (camera.height + kCellPx - 1) / kCellPx;
  fr.grid.assign(static_cast<std::size_t>(fr.grid_cols * fr.grid_rows), {});
  for (int i = 0; i < static_cast<int>(fr.keypoints.size()); ++i) {
    const int cx =
        std::clamp(static_cast<int>(fr.keypoints[static_cast<std::size_t>(i)].pt.x) / kCellPx, 0,
                   fr.grid_cols - 1);
    const int cy =
        std::clamp(static_cast<int>(fr.keypoints[static_cast<std::size_t>(i)].pt.y) / kCellPx, 0,
                   fr.grid_rows - 1);
    fr.grid[static_cast<std::size_t>(cy * fr.grid_cols + cx)].push_back(i);
  }
  fr.match.assign(fr.keypoints.size(), -1);
  return fr;
}

}  // namespace clb::estimation::orb
