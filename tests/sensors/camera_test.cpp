#include "clbench/sensors/camera.hpp"

#include <gtest/gtest.h>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"

namespace clb::sensors {
namespace {

TEST(Camera, ReferenceRigLoads) {
  CameraParams c;
  config::loadFile(std::string(CLBENCH_SOURCE_DIR) + "/configs/cameras/stereo_vi.yaml", c);
  EXPECT_EQ(c.width, 752);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.fx(), 360.0653);
  EXPECT_DOUBLE_EQ(c.baseline, 0.11);
  EXPECT_EQ(c.periodNs(), 33333333);
  EXPECT_THROW(config::loadText("clip_near: 2\nclip_far: 1\n", "bad.yaml", c), ConfigError);
}

TEST(Camera, PixelRaysInvertTheDistortion) {
  CameraParams c;
  c.width = 40;
  c.height = 30;
  c.intrinsics = Eigen::Vector4d(30, 31, 20, 15);
  c.distortion_coeffs = Eigen::Vector4d(-0.28, 0.07, 0.0002, -0.0003);
  const auto rays = pixelRays(c);
  for (int v = 0; v < c.height; v += 7) {
    for (int u = 0; u < c.width; u += 9) {
      const auto& r = rays[static_cast<std::size_t>(v * c.width + u)];
      const Vec2 px = projectPoint(c, Vec3(r.x(), r.y(), 1.0));
      EXPECT_NEAR(px.x(), u, 1e-3);
      EXPECT_NEAR(px.y(), v, 1e-3);
    }
  }
  // without distortion the ray is the pinhole's
  c.distortion_coeffs.setZero();
  const auto straight = pixelRays(c);
  EXPECT_FLOAT_EQ(straight[0].x(), -20.0f / 30.0f);
}

TEST(Camera, DefaultMountLooksForwardFromTheReferencePosition) {
  const SE3 T_b_c = defaultLeftCameraMount();
  EXPECT_TRUE(T_b_c.translation().isApprox(Vec3(0.15, -0.0125, 0.30)));
  EXPECT_TRUE((T_b_c.linear() * Vec3(0, 0, 1)).isApprox(Vec3(1, 0, 0)));   // optical z = forward
  EXPECT_TRUE((T_b_c.linear() * Vec3(1, 0, 0)).isApprox(Vec3(0, -1, 0)));  // image x = robot right
  EXPECT_TRUE((T_b_c.linear() * Vec3(0, 1, 0)).isApprox(Vec3(0, 0, -1)));  // image y = down
}

}  // namespace
}  // namespace clb::sensors
