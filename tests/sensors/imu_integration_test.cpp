// Dead reckoning: the noise-free IMU on the ODE robot, integrated, reproduces the true pose.
#include <gtest/gtest.h>

#include "common/imu_fixtures.hpp"

#include <cmath>
#include <cstdio>

#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/sensors/imu.hpp"

namespace clb::sensors {
namespace {

ImuParams noiseFree(double rate_hz) { return clb::testing::noiseFreeImu(rate_hz); }

/// The IMU frame's pose and velocity integrated from its samples: rotate by rate * dt and
/// apply the specific force at the interval's middle rotation (see imu.hpp); trapezoidal
/// position.
struct DeadReckoning {
  Mat3 R_w_i;
  Vec3 p_w;
  Vec3 v_w;
  double gravity;

  void integrate(const ImuSample& s, double dt) {
    const Vec3 phi = s.gyro * dt;
    const Mat3 R_mid = R_w_i * expSO3(0.5 * phi);
    const Vec3 v_next = v_w + (R_mid * s.accel - Vec3(0.0, 0.0, gravity)) * dt;
    p_w += 0.5 * (v_w + v_next) * dt;
    v_w = v_next;
    R_w_i = normalizeRotation(R_w_i * expSO3(phi));
  }
};

void checkDeadReckoning(double rate_hz) {
  const dynamics::RobotParams robot_params;
  dynamics::RobotDynamics robot(robot_params, Pose2{9.0, -5.0, kPi});
  const SE3 T_b_i = robot_params.imu_mount.T_b_s();
  Imu imu(noiseFree(rate_hz), robot_params.gravity, RandomStreams(3));
  const RateSchedule commands(100.0);

  const dynamics::FrameState start = robot.frameState(T_b_i);
  ImuReading first = imu.sample(start);
  EXPECT_EQ(first.measured.gyro, first.ideal.gyro);
  DeadReckoning dr{start.R_w_f(), start.T_w_f.translation(), start.v_w, robot_params.gravity};

  const TimeNs end_ns = 10 * kNsPerSecond;
  std::int64_t next_command = 0;
  TimeNs last_imu_ns = 0;
  double max_speed = 0.0;
  double max_rate = 0.0;
  while (imu.nextSampleTime() <= end_ns) {
    // events in scheduler order at one instant: dynamics, IMU, controller
    const TimeNs t_next = std::min(imu.nextSampleTime(), commands.at(next_command));
    robot.stepTo(t_next);
    ASSERT_EQ(robot.time(), t_next);
    if (t_next == imu.nextSampleTime()) {
      const ImuReading r = imu.sample(robot.frameState(T_b_i));
      EXPECT_EQ(r.measured.accel, r.ideal.accel);
      dr.integrate(r.measured, toSeconds(r.measured.t_ns - last_imu_ns));
      last_imu_ns = r.measured.t_ns;
    }
    if (t_next == commands.at(next_command)) {
      const double t = toSeconds(t_next);
      robot.command(0.6 + 0.4 * std::sin(0.7 * t),
                    0.9 * std::sin(0.9 * t) + 0.3 * std::cos(2.1 * t));
      ++next_command;
    }
    max_speed = std::max(max_speed, robot.baseState().v_w.norm());
    max_rate = std::max(max_rate, std::abs(robot.baseState().omega_w.z()));
  }
  const dynamics::FrameState truth = robot.frameState(T_b_i);
  ASSERT_EQ(truth.t_ns, end_ns);
  const double position_error = (dr.p_w - truth.T_w_f.translation()).norm();
  const double rotation_error = angleBetween(Quat(dr.R_w_i), Quat(truth.R_w_f()));
  const double velocity_error = (dr.v_w - truth.v_w).norm();
  const double travelled = (truth.T_w_f.translation() - start.T_w_f.translation()).norm();
  std::printf(
      "dead reckoning %.0f Hz over 10 s (%.2f m from the start, max %.2f m/s, %.2f rad/s): "
      "position error %.3g m, rotation error %.3g rad, velocity error %.3g m/s\n",
      rate_hz, travelled, max_speed, max_rate, position_error, rotation_error, velocity_error);
  EXPECT_GT(travelled, 2.0);  // it really drove
  EXPECT_LT(position_error, 0.01);
  EXPECT_LT(rotation_error, 1e-6);
  EXPECT_EQ(robot.odeMessageCount(), 0);
}

TEST(ImuDeadReckoning, NoiseFree200HzReproducesTheTruePoseAfter10s) { checkDeadReckoning(200.0); }

TEST(ImuDeadReckoning, NoiseFree100HzReproducesTheTruePoseAfter10s) { checkDeadReckoning(100.0); }

}  // namespace
}  // namespace clb::sensors
