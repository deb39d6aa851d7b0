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

sensors::Image8 toImage(const cv::Mat& m) {
  sensors::Image8 img{m.cols, m.rows, {}};
  img.pixels.assign(m.datastart, m.dataend);
  return img;
}

TEST(OrbStereo, RecoversAKnownSubPixelDisparity) {
  sensors::CameraParams camera;  // 752 x 480, fx 360.0653, baseline 0.11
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
  const std::size_t i = static_cast<std::size_t>(
      std::find_if(f.depth.begin(), f.depth.end(), [](float d) { return d > 0; }) -
      f.depth.begin());
  EXPECT_NEAR(f.point(i, camera).z(), camera.fx() * camera.baseline / disparity, 0.05);
}

TEST(OrbStereo, FeaturesSpreadOverTheGridAndAreDeterministic) {
  sensors::CameraParams camera;
  const cv::Mat left = texture(camera.width, camera.height);
  OrbStereoParams p;
  const OrbStereoExtractor extractor(p, camera);
  const StereoFeatures a = extractor.extract(toImage(left), toImage(left));
  const StereoFeatures b = extractor.extract(toImage(left), toImage(left));
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (std::size_t i = 0; i < a.keypoints.size(); ++i)
    EXPECT_EQ(a.keypoints[i].pt, b.keypoints[i].pt);
  // every grid cell holds some features on an evenly textured image
  std::vector<int> cells(static_cast<std::size_t>(p.grid_cols * p.grid_rows), 0);
  for (const auto& kp : a.keypoints) {
    ++cells[static_cast<std::size_t>(static_cast<int>(kp.pt.y * p.grid_rows / camera.height) *
                                         p.grid_cols +
                                     static_cast<int>(kp.pt.x * p.grid_cols / camera.width))];
  }
  EXPECT_GT(std::count_if(cells.begin(), cells.end(), [](int c) { return c > 0; }),
            static_cast<long>(cells.size() * 9 / 10));
  // identical images have zero disparity, below min_disparity_px: at most a stray false match
  EXPECT_LE(a.matched, static_cast<int>(a.keypoints.size() / 100));
}

// A point keeps its place when the view zooms: a keypoint on level L of the image, mapped by
// the zoom, lands on its match on level L + 1 of the zoomed image. OpenCV's nominal level
// scale puts every level's keypoints off by a level-dependent shift (up to 0.8 px here
// without levelZeroPosition), which tilts a map whose points change level as the camera
// approaches them.
TEST(OrbStereo, KeypointsOfNeighbouringLevelsAgreeUnderAZoom) {
  sensors::CameraParams camera;
  const cv::Mat image = texture(camera.width, camera.height);
  const double zoom = 1.2, cx = (camera.width - 1) / 2.0, cy = (camera.height - 1) / 2.0;
  const cv::Mat forward =
      (cv::Mat_<double>(2, 3) << zoom, 0, cx - zoom * cx, 0, zoom, cy - zoom * cy);
  cv::Mat zoomed;
  cv::warpAffine(image, zoomed, forward, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  OrbStereoParams p;
  p.scale_factor = zoom;
  // the level geometry alone: CLAHE's tiles do not zoom with the image, so the equalized
  // base's corners move by more than the geometry under a zoom
  p.contrast_clip = 0.0;
  p.fast_threshold = 4;
  const OrbStereoExtractor extractor(p, camera);
  const StereoFeatures a = extractor.detectLeft(toImage(image)),
                       b = extractor.detectLeft(toImage(zoomed));
  std::vector<double> sum_x(8, 0.0), sum_y(8, 0.0);
  std::vector<int> n(8, 0);
  for (std::size_t i = 0; i < a.keypoints.size(); ++i) {
    const cv::KeyPoint& k = a.keypoints[i];
    if (k.octave < 1 || k.octave > 5) continue;
    const double px = cx + zoom * (k.pt.x - cx), py = cy + zoom * (k.pt.y - cy);
    int best = 41;
    int best_j = -1;
    for (std::size_t j = 0; j < b.keypoints.size(); ++j) {
      const cv::KeyPoint& m = b.keypoints[j];
      if (m.octave != k.octave + 1 || std::hypot(m.pt.x - px, m.pt.y - py) > 3.0) continue;
      const int d =
          static_cast<int>(cv::norm(a.descriptors.row(static_cast<int>(i)),
                                    b.descriptors.row(static_cast<int>(j)), cv::NORM_HAMMING));
      if (d < best) {
        best = d;
        best_j = static_cast<int>(j);
      }
    }
    if (best_j < 0) continue;
    const cv::KeyPoint& m = b.keypoints[static_cast<std::size_t>(best_j)];
    sum_x[static_cast<std::size_t>(k.octave)] += m.pt.x - px;
    sum_y[static_cast<std::size_t>(k.octave)] += m.pt.y - py;
    ++n[static_cast<std::size_t>(k.octave)];
  }
  for (int level = 1; level <= 5; ++level) {
    const std::size_t l = static_cast<std::size_t>(level);
    if (n[l] < 20) continue;  // too few for a mean
    SCOPED_TRACE("level " + std::to_string(level) + ", " + std::to_string(n[l]) + " matches");
    EXPECT_LT(std::abs(sum_x[l] / n[l]), 0.25);
    EXPECT_LT(std::abs(sum_y[l] / n[l]), 0.25);
  }
  EXPECT_GE(std::count_if(n.begin(), n.end(), [](int c) { return c >= 20; }), 3);
}

TEST(OrbStereo, LevelZeroPositionUndoesTheRoundedLevelSize) {
  // level 2 of 752 x 480 at 1.2: 522 x 333 pixels (480 / 1.44 = 333.3 rounds down)
  cv::KeyPoint kp(cv::Point2f(100.0f * 1.44f, 200.0f * 1.44f), 31.0f, -1.0f, 0.0f, 2);
  const cv::Point2f p = levelZeroPosition(kp, cv::Size(752, 480), 1.2);
  EXPECT_NEAR(p.x, 100.5 * 752.0 / 522.0 - 0.5, 1e-3);
  EXPECT_NEAR(p.y, 200.5 * 480.0 / 333.0 - 0.5, 1e-3);
  kp.octave = 0;
  EXPECT_EQ(levelZeroPosition(kp, cv::Size(752, 480), 1.2), kp.pt);
}

}  // namespace
}  // namespace clb::estimation::orb
