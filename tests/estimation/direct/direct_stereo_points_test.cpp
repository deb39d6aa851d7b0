#include "clbench/estimation/direct/stereo_points.hpp"

#include <gtest/gtest.h>

#include "clbench/estimation/direct/depth_filter.hpp"
#include "clbench/estimation/direct/image_pyramid.hpp"
#include "direct_test_scene.hpp"

namespace clb::estimation::direct {
namespace {

TEST(StereoPoints, FeaturesOnAPlaneGetItsDepth) {
  sensors::CameraParams camera;
  constexpr double kDepth = 2.5;
  Pyramid left, right;
  buildPyramid(testing::renderPlane(camera, kDepth, SE3::Identity()), 2, left);
  buildPyramid(
      testing::renderPlane(camera, kDepth, makeSE3(Mat3::Identity(), Vec3(camera.baseline, 0, 0))),
      2, right);
  StereoDetector detector(camera, {});
  const std::vector<bool> occupied(
      static_cast<std::size_t>(detector.gridCols() * detector.gridRows()), false);
  const std::vector<StereoFeature> found =
      detector.detect(left.levels[0], left.levels[1], right.levels[0], right.levels[1], occupied);
  int with_depth = 0;
  for (const StereoFeature& f : found) {
    if (f.depth < 0) continue;
    ++with_depth;
    // a quarter of a pixel of disparity at 15.8 px is 1.6 % of the depth
    EXPECT_NEAR(f.depth, kDepth, 0.04) << "at " << f.px.transpose();
  }
  EXPECT_GT(with_depth, static_cast<int>(found.size()) / 2);
  EXPECT_GT(with_depth, 50);
  // occupied cells get no new feature
  const std::vector<bool> full(occupied.size(), true);
  EXPECT_TRUE(
      detector.detect(left.levels[0], left.levels[1], right.levels[0], right.levels[1], full)
          .empty());
}

TEST(DepthFilter, ConvergesToThePlaneDepth) {
  sensors::CameraParams camera;
  constexpr double kDepth = 2.5;
  const sensors::Image8 ref_img = testing::renderPlane(camera, kDepth, SE3::Identity());
  Pyramid ref;
  buildPyramid(ref_img, 1, ref);
  const Vec2 px(300, 200);
  Seed seed = makeSeed(0, px, 1.0 / 4.0);  // believed at 4 m, wide open
  for (int k = 1; k <= 6; ++k) {
    const SE3 T_ref_cur = makeSE3(Mat3::Identity(), Vec3(0.04 * k, 0.01 * k, 0.0));
    Pyramid cur;
    buildPyramid(testing::renderPlane(camera, kDepth, T_ref_cur), 1, cur);
    updateSeed(seed, camera, ref.levels[0], cur.levels[0], T_ref_cur.inverse(), 0.8);
  }
  EXPECT_GE(seed.updates, 4);
  EXPECT_NEAR(1.0 / seed.mu, kDepth, 0.05);
  EXPECT_LT(std::sqrt(seed.sigma2), 0.05 * seed.mu);
}

}  // namespace
}  // namespace clb::estimation::direct
