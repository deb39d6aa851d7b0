#include "clbench/dynamics/robot_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <string_view>

#include "clbench/core/random.hpp"

namespace clb::dynamics {
namespace {

constexpr TimeNs kSecond = kNsPerSecond;

Pose2 startPose() { return Pose2{9.0, -5.0, kPi}; }

/// Appends the raw bytes of a state to `bytes` (for hashing a trajectory).
void appendBytes(std::string& bytes, const FrameState& s) {
  const auto add = [&bytes](const double* p, std::size_t n) {
    bytes.append(reinterpret_cast<const char*>(p), n * sizeof(double));
  };
  add(s.T_w_f.matrix().data(), 16);
  add(s.v_w.data(), 3);
  add(s.omega_w.data(), 3);
  add(s.a_w.data(), 3);
}

/// Drives 3 s of a varying command (changed every 10 ms) and hashes every step's state.
std::uint64_t hashOfDrive(double v_scale) {
  RobotDynamics robot(RobotParams{}, startPose(), 0, 7);
  std::string bytes;
  for (int k = 0; k < 3000; ++k) {
    if (k % 10 == 0) {
      const double t = 1e-3 * k;
      robot.command(v_scale * (0.5 + 0.3 * std::sin(t)), 0.8 * std::sin(2.0 * t));
    }
    robot.step();
    appendBytes(bytes, robot.baseState());
  }
  EXPECT_EQ(robot.odeMessageCount(), 0);
  return stableHash(bytes);
}

TEST(RobotDynamics, RestsOnTheFloorWithoutCommand) {
  const RobotParams p;
  RobotDynamics robot(p, startPose());
  robot.stepTo(2 * kSecond);
  EXPECT_EQ(robot.time(), 2 * kSecond);
  const FrameState s = robot.baseState();
  EXPECT_NEAR(s.T_w_f.translation().x(), 9.0, 1e-5);
  EXPECT_NEAR(s.T_w_f.translation().y(), -5.0, 1e-5);
  EXPECT_NEAR(s.T_w_f.translation().z(), p.base_link_height, 1e-4);
  EXPECT_NEAR(yawFromRotation(s.R_w_f()), kPi, 1e-6);
  EXPECT_LT(s.v_w.norm(), 1e-5);
  // at rest the accelerometer reads +g along body z
  EXPECT_LT((s.specificForce(p.gravity) - Vec3(0.0, 0.0, 9.8)).norm(), 1e-3);
  EXPECT_EQ(robot.odeMessageCount(), 0);
}

TEST(RobotDynamics, DrivesForwardAtTheCommandedSpeed) {
  RobotDynamics robot(RobotParams{}, startPose());
  for (int k = 0; k < 200; ++k) {  // 2 s, a command every 10 ms
    robot.command(0.5, 0.0);
    robot.stepTo(robot.time() + 10 * kNsPerMs);
  }
  const FrameState s = robot.baseState();
  // heading pi: forward is world -x
  EXPECT_NEAR(s.v_w.x(), -0.5, 5e-3);
  EXPECT_NEAR(s.v_w.y(), 0.0, 1e-3);
  EXPECT_NEAR(s.v_f().x(), 0.5, 5e-3);
  // 1 m at full speed, less the spin-up (traction-limited, well under 0.1 s)
  const double travelled = 9.0 - s.T_w_f.translation().x();
  EXPECT_LT(travelled, 1.0);
  EXPECT_GT(travelled, 0.95);
  EXPECT_NEAR(yawFromRotation(s.R_w_f()), kPi, 1e-3);
  EXPECT_EQ(robot.odeMessageCount(), 0);
}

TEST(RobotDynamics, TurnsInPlaceAtTheCommandedRate) {
  RobotDynamics robot(RobotParams{}, startPose());
  for (int k = 0; k < 100; ++k) {
    robot.command(0.0, 1.0);
    robot.stepTo(robot.time() + 10 * kNsPerMs);
  }
  const FrameState s = robot.baseState();
  EXPECT_NEAR(s.omega_w.z(), 1.0, 1e-2);
  EXPECT_NEAR(s.omega_f().z(), 1.0, 1e-2);
  EXPECT_LT((s.T_w_f.translation().head<2>() - Vec2(9.0, -5.0)).norm(), 5e-3);
  EXPECT_NEAR(wrapAngle(yawFromRotation(s.R_w_f()) - kPi), 1.0, 0.02);
}

TEST(RobotDynamics, StopsWhenCommandsTimeOut) {
  const RobotParams p;
  RobotDynamics robot(p, startPose());
  robot.command(0.5, 0.0);
  robot.stepTo(fromSeconds(0.599));
  EXPECT_GT(robot.wheelTargets().left, 0.0);
  robot.stepTo(fromSeconds(0.6));
  EXPECT_EQ(robot.wheelTargets().left, 0.0);
  EXPECT_EQ(robot.wheelTargets().right, 0.0);
  robot.stepTo(2 * kSecond);
  const FrameState s = robot.baseState();
  EXPECT_LT(s.v_w.norm(), 1e-3);
  // about 0.6 s at 0.5 m/s, then a hard stop
  EXPECT_NEAR(9.0 - s.T_w_f.translation().x(), 0.3, 0.02);
}

TEST(RobotDynamics, WheelSpeedsFollowTheDifferentialDriveModel) {
  const WheelSpeeds w = wheelSpeedsFor(0.5, 1.0, 0.035, 0.23);
  EXPECT_DOUBLE_EQ(w.left, (0.5 - 0.115) / 0.035);
  EXPECT_DOUBLE_EQ(w.right, (0.5 + 0.115) / 0.035);
}

TEST(RobotDynamics, SameCommandsGiveTheSameBytes) {
  const std::uint64_t a = hashOfDrive(1.0);
  const std::uint64_t b = hashOfDrive(1.0);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, hashOfDrive(1.01));
}

TEST(RobotDynamics, MountedFrameFollowsTheBase) {
  const RobotParams p;
  RobotDynamics robot(p, startPose());
  for (int k = 0; k < 100; ++k) {
    robot.command(0.4, 0.7);
    robot.stepTo(robot.time() + 10 * kNsPerMs);
  }
  const SE3 T_b_i = p.imu_mount.T_b_s();
  const FrameState base = robot.baseState();
  const FrameState imu = robot.frameState(T_b_i);
  EXPECT_LT(((base.T_w_f * T_b_i).matrix() - imu.T_w_f.matrix()).norm(), 1e-12);
  // rigid-body velocity transfer from base_link to the IMU
  const Vec3 lever_w = base.R_w_f() * T_b_i.translation();
  EXPECT_LT((imu.v_w - (base.v_w + base.omega_w.cross(lever_w))).norm(), 1e-12);
  EXPECT_LT((imu.omega_w - base.omega_w).norm(), 1e-15);

  // the velocity matches the finite difference of positions over one step
  const Vec3 p0 = imu.T_w_f.translation();
  robot.command(0.4, 0.7);
  robot.step();
  const FrameState next = robot.frameState(T_b_i);
  const Vec3 fd = (next.T_w_f.translation() - p0) / p.stepSeconds();
  EXPECT_LT((fd - next.v_w).norm(), 1e-4);
  EXPECT_LT((next.a_w - (next.v_w - imu.v_w) / p.stepSeconds()).norm(), 1e-9);
}

TEST(RobotDynamics, StateWithinTheLastStepInterpolatesTheStepMotion) {
  const RobotParams p;
  RobotDynamics robot(p, startPose());
  for (int k = 0; k < 50; ++k) {
    robot.command(0.5, 0.5);
    robot.stepTo(robot.time() + 10 * kNsPerMs);
  }
  const FrameState before = robot.baseState();
  robot.step();
  const FrameState after = robot.baseState();
  const FrameState mid = robot.frameStateAt(SE3::Identity(), robot.time() - p.physics_step_ns / 2);
  EXPECT_EQ(mid.t_ns, robot.time() - p.physics_step_ns / 2);
  const Vec3 expected_mid = 0.5 * (before.T_w_f.translation() + after.T_w_f.translation());
  EXPECT_LT((mid.T_w_f.translation() - expected_mid).norm(), 1e-7);
  const double yaw_mid = yawFromRotation(mid.R_w_f());
  EXPECT_NEAR(wrapAngle(yaw_mid - yawFromRotation(before.R_w_f())),
              wrapAngle(yawFromRotation(after.R_w_f()) - yaw_mid), 1e-9);
  const FrameState end = robot.frameStateAt(SE3::Identity(), robot.time());
  EXPECT_EQ(end.T_w_f.matrix(), after.T_w_f.matrix());
}

TEST(RobotDynamics, StepToStopsAtTheFirstStepBoundaryAtOrAfter) {
  RobotDynamics robot(RobotParams{}, startPose(), 5 * kNsPerMs);
  EXPECT_EQ(robot.stepTo(fromSeconds(0.0333333)), 34 * kNsPerMs);
  EXPECT_EQ(robot.stepTo(20 * kNsPerMs), 34 * kNsPerMs);
}

}  // namespace
}  // namespace clb::dynamics
