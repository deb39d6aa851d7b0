#include "clbench/estimation/direct/feature_alignment.hpp"

#include <gtest/gtest.h>

#include "direct_test_scene.hpp"

namespace clb::estimation::direct {
namespace {

Vec2 project(const sensors::CameraParams& c, const Vec3& p) {
  return Vec2(c.fx() * p.x() / p.z() + c.cx(), c.fy() * p.y() / p.z() + c.cy());
}

TEST(FeatureAlignment, AffineWarpOfAPureTranslationAlongTheAxisIsAScale) {
  sensors::CameraParams camera;
  // moving 1 m towards a point at 4 m magnifies its neighbourhood by 4/3
  const SE3 T_cur_ref = makeSE3(Mat3::Identity(), Vec3(0, 0, -1.0));
  const Mat2 A = affineWarp(camera, Vec2(camera.cx(), camera.cy()), 4.0, T_cur_ref);
  EXPECT_NEAR(A(0, 0), 4.0 / 3.0, 1e-9);
  EXPECT_NEAR(A(1, 1), 4.0 / 3.0, 1e-9);
  EXPECT_NEAR(A(0, 1), 0.0, 1e-9);
  EXPECT_EQ(searchLevel(A, 4), 0);
  EXPECT_EQ(searchLevel(4.0 * Mat2::Identity(), 4), 2);
}

TEST(FeatureAlignment, RefinesAReprojectionToASmallFractionOfAPixel) {
  sensors::CameraParams camera;
  constexpr double kDepth = 3.0;
  const SE3 T_ref_cur = makeSE3(expSO3(Vec3(0.0, 0.05, 0.03)), Vec3(0.25, 0.05, 0.3));
  Pyramid ref, cur;
  buildPyramid(testing::renderPlane(camera, kDepth, SE3::Identity()), 4, ref);
  buildPyramid(testing::renderPlane(camera, kDepth, T_ref_cur), 4, cur);
  const SE3 T_cur_ref = T_ref_cur.inverse();
  int aligned = 0, tried = 0;
  for (int v = 60; v < camera.height - 60; v += 60) {
    for (int u = 60; u < camera.width - 60; u += 60) {
      const Vec2 px_ref(u, v);
      const Vec3 p_ref =
          kDepth * Vec3((u - camera.cx()) / camera.fx(), (v - camera.cy()) / camera.fy(), 1.0);
      const Vec2 truth = project(camera, T_cur_ref * p_ref);
      if (truth.x() < 20 || truth.y() < 20 || truth.x() > camera.width - 20 ||
          truth.y() > camera.height - 20)
        continue;
      const Mat2 A = affineWarp(camera, px_ref, kDepth, T_cur_ref);
      BorderedPatch patch;
      ASSERT_TRUE(warpPatch(ref.levels[0], px_ref, A, 0, patch));
      ++tried;
      Vec2 px = truth + Vec2(1.6, -1.2);  // a prediction off by 2 px
      if (align2D(cur.levels[0], patch, 20, px)) {
        ++aligned;
        EXPECT_LT((px - truth).norm(), 0.1) << "at " << px_ref.transpose();
      }
    }
  }
  EXPECT_GE(tried, 20);
  EXPECT_GE(aligned, tried * 8 / 10);
}

}  // namespace
}  // namespace clb::estimation::direct
