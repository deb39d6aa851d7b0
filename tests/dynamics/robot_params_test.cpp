#include "clbench/dynamics/robot_params.hpp"

#include <gtest/gtest.h>

#include "clbench/config/config.hpp"

namespace clb::dynamics {
namespace {

TEST(RobotParams, ShippedTurtlebotFileHasTheReferenceFigures) {
  RobotParams p;
  p.chassis_mass = 0.0;  // must come back from the file
  config::loadFile(std::string(CLBENCH_SOURCE_DIR) + "/configs/robots/turtlebot2.yaml", p);
  const RobotParams defaults;
  EXPECT_EQ(config::toYaml(p), config::toYaml(defaults));
  EXPECT_EQ(p.chassis_mass, 2.4);
  EXPECT_EQ(p.wheel_separation, 0.230);
  EXPECT_EQ(p.wheel_radius, 0.035);
  EXPECT_EQ(p.physics_step_ns, 1'000'000);
}

TEST(RobotParams, CameraMountMatchesTheReferenceCameraImuExtrinsic) {
  const RobotParams p;
  const SE3 T_b_c = p.left_camera_mount.T_b_s();
  // optical axes: z forward (base x), x right (base -y), y down (base -z)
  EXPECT_LT((T_b_c.linear().col(2) - Vec3::UnitX()).norm(), 1e-12);
  EXPECT_LT((T_b_c.linear().col(0) + Vec3::UnitY()).norm(), 1e-12);
  EXPECT_LT((T_b_c.linear().col(1) + Vec3::UnitZ()).norm(), 1e-12);
  // the reference camera w.r.t. IMU: p = (0.094, -0.074, 0.280), q = (-0.5, 0.5, -0.5, 0.5)
  const SE3 T_i_c = p.imu_mount.T_b_s().inverse() * T_b_c;
  EXPECT_LT((T_i_c.translation() - Vec3(0.094, -0.074, 0.280)).norm(), 1e-3);
  EXPECT_LT(angleBetween(Quat(T_i_c.linear()), Quat(-0.5, 0.5, -0.5, 0.5)), 1e-12);
  // the right camera is 0.11 m to the robot's right
  const SE3 T_b_r = p.T_b_right_camera();
  EXPECT_LT((T_b_r.translation() - Vec3(0.15, -0.1225, 0.30)).norm(), 1e-12);
  EXPECT_LT((T_b_r.linear() - T_b_c.linear()).norm(), 1e-15);
}

TEST(RobotParams, RejectsANonUnitMountQuaternion) {
  RobotParams p;
  EXPECT_THROW(config::loadText("imu_mount: {orientation_wxyz: [1, 1, 0, 0]}\n", "test", p),
               ConfigError);
}

}  // namespace
}  // namespace clb::dynamics
