#include "clbench/estimation/orb/stereo_features.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "clbench/core/random.hpp"

namespace clb::estimation::orb {
namespace {

/// A deterministic texture with structure at several scales.
cv::Mat texture(int w, int h) {
  cv::Mat img(h, w, CV_32F);
  Rng rng(5);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) img.at<float>(y, x) = static_cast<float>(rng.uniform());
  }
  cv::Mat coarse, out;
  cv::GaussianBlur(img, coarse, cv::Size(0, 0), 6.0);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.2);
  out = 0.5 * img + 2.0 * (coarse - 0.5) + 0.25;
  cv::Mat u8;
  out.convertTo(u8, CV_8U, 255.0);
  return u8;
}

render::Image8 toImage(const cv::Mat& m) {
  render::Image8 img{m.cols, m.rows, {}};
  img.pixels.assign(m.datastart, m.dataend);
  return img;
}

TEST(OrbStereo, RecoversAKnownSubPixelDisparity) {
  render::CameraParams camera;  // 752 x 480, fx 360.0653, baseline 0.11
  const cv::Mat left = texture(camera.width, camera.height);
  cv::Mat right;
  const double disparity = 7.25;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -disparity, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const OrbStereoExtractor extractor(OrbStereoParams{}, camera);
  const StereoFeatures f = extractor.extract(toImage(left), toImage(right));
  ASSERT_GT(f.matched, 200);
  std::vector<double> errors;
  for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
    if (f.depth[i] > 0) errors.push_back(std::abs(f.keypoints[i].pt.x - f.right_x[i] - disparity));
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.1);        // median sub-pixel error
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.35);  // 90th percentile
  // depth from disparity: bf / d
  const std::size_t i = static_cast<std::size_t>(std::find_if(f.depth.begin(), f.depth.end(), [](float d) { return d > 0; }) - f.depth.begin());
  EXPECT_NEAR(f.point(i, camera).z(), camera.fx() * camera.baseline / disparity, 0.05);
}

TEST(OrbStereo, FeaturesSpreadOverTheGridAndAreDeterministic) {
  render::CameraParams camera;
  const cv::Mat left = texture(camera.width, camera.height);
  OrbStereoParams p;
  const OrbStereoExtractor extractor(p, camera);
  const StereoFeatures a = extractor.extract(toImage(left), toImage(left));
  const StereoFeatures b = extractor.extract(toImage(left), toImage(left));
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (std::size_t i = 0; i < a.keypoints.size(); ++i) EXPECT_EQ(a.keypoints[i].pt, b.keypoints[i].pt);
  // every grid cell holds some features on an evenly textured image
  std::vector<int> cells(static_cast<std::size_t>(p.grid_cols * p.grid_rows), 0);
  for (const auto& kp : a.keypoints) {
    ++cells[static_cast<std::size_t>(static_cast<int>(kp.pt.y * p.grid_rows / camera.height) * p.grid_cols +
                                     static_cast<int>(kp.pt.x * p.grid_cols / camera.width))];
  }
  EXPECT_GT(std::count_if(cells.begin(), cells.end(), [](int c) { return c > 0; }), static_cast<long>(cells.size() * 9 / 10));
  // identical images have zero disparity, below min_disparity_px: at most a stray false match
  EXPECT_LE(a.matched, static_cast<int>(a.keypoints.size() / 100));
}

}  // namespace
}  // namespace clb::estimation::orb
