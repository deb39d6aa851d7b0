#include "clbench/estimation/direct/sparse_alignment.hpp"

#include <gtest/gtest.h>

#include "direct_test_scene.hpp"

namespace clb::estimation::direct {
namespace {

/// An analytic image and its gradient.
double intensity(const Vec2& u) {
  return std::sin(0.05 * u.x()) + std::cos(0.07 * u.y()) + 0.001 * u.x() * u.y();
}
Vec2 gradient(const Vec2& u) {
  return Vec2(0.05 * std::cos(0.05 * u.x()) + 0.001 * u.y(),
              -0.07 * std::sin(0.07 * u.y()) + 0.001 * u.x());
}

TEST(SparseAlignment, InverseCompositionalJacobianMatchesNumericDifferentiation) {
  const double fx = 360.0, fy = 350.0, cx = 376.0, cy = 240.0;
  const auto pixel = [&](const Vec3& p, int level) -> Vec2 {
    return Vec2(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy) / static_cast<double>(1 << level);
  };
  for (const Vec3& p : {Vec3(0.3, -0.2, 2.5), Vec3(-1.1, 0.4, 1.2), Vec3(0.05, 0.9, 6.0)}) {
    for (const int level : {0, 2}) {
      const Row6 J = photometricJacobian(gradient(pixel(p, level)), p, fx, fy, level);
      for (int i = 0; i < 6; ++i) {
        constexpr double h = 1e-6;
        Vec6 d = Vec6::Zero();
        d[i] = h;
        const double numeric =
            (intensity(pixel(expSE3(d) * p, level)) - intensity(pixel(expSE3(-d) * p, level))) /
            (2 * h);
        EXPECT_NEAR(J[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric)))
            << "p " << p.transpose() << " level " << level << " i " << i;
      }
    }
  }
}

TEST(SparseAlignment, RecoversASmallMotionOverATexturedPlane) {
  sensors::CameraParams camera;
  constexpr double kDepth = 3.0;
  const SE3 T_ref_cur = makeSE3(expSO3(Vec3(0.004, -0.01, 0.006)), Vec3(0.03, -0.01, 0.05));
  Pyramid ref, cur;
  buildPyramid(testing::renderPlane(camera, kDepth, SE3::Identity()), 4, ref);
  buildPyramid(testing::renderPlane(camera, kDepth, T_ref_cur), 4, cur);
  std::vector<AlignmentPoint> points;
  for (int v = 40; v < camera.height - 40; v += 40) {
    for (int u = 40; u < camera.width - 40; u += 40) {
      const Vec2 px(u, v);
      points.push_back({px, kDepth * Vec3((u - camera.cx()) / camera.fx(),
                                          (v - camera.cy()) / camera.fy(), 1.0)});
    }
  }
  SparseAligner aligner(camera);
  SE3 T_cur_ref = SE3::Identity();
  const AlignmentResult r =
      aligner.align(ref, cur, points, {.max_level = 3, .min_level = 0}, T_cur_ref);
  ASSERT_TRUE(r.converged);
  const SE3 err = T_cur_ref * T_ref_cur;
  EXPECT_LT(err.translation().norm(), 1e-3);
  EXPECT_LT(radToDeg(Eigen::AngleAxisd(err.linear()).angle()), 0.02);
  EXPECT_GT(r.patches, static_cast<int>(points.size()) / 2);
}

TEST(SparseAlignment, TooFewPatchesIsNotConverged) {
  sensors::CameraParams camera;
  Pyramid ref;
  buildPyramid(testing::renderPlane(camera, 3.0, SE3::Identity()), 4, ref);
  SparseAligner aligner(camera);
  SE3 T = SE3::Identity();
  const std::vector<AlignmentPoint> one{{Vec2(300, 200), Vec3(0, 0, 3)}};
  EXPECT_FALSE(aligner.align(ref, ref, one, {}, T).converged);
  EXPECT_TRUE(T.matrix().isApprox(SE3::Identity().matrix()));
}

}  // namespace
}  // namespace clb::estimation::direct
