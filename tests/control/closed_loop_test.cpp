#include "clbench/control/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "clbench/control/desired_trajectory.hpp"
#include "clbench/control/near_identity.hpp"
#include "clbench/core/error.hpp"

namespace clb::control {
namespace {

TEST(KinematicUnicycle, IntegratesConstantVelocitiesExactly) {
  KinematicUnicycle straight(Pose2{1.0, 2.0, kPi / 2});
  straight.advance({0.5, 0.0}, 2 * kNsPerSecond);
  EXPECT_NEAR(straight.pose().x, 1.0, 1e-12);
  EXPECT_NEAR(straight.pose().y, 3.0, 1e-12);
  // a full circle of radius 1 returns to the start
  KinematicUnicycle circle(Pose2{});
  circle.advance({1.0, 1.0}, fromSeconds(kPi));
  EXPECT_NEAR(circle.pose().x, 0.0, 1e-6);
  EXPECT_NEAR(circle.pose().y, 2.0, 1e-6);
  circle.advance({1.0, 1.0}, fromSeconds(kPi));
  EXPECT_NEAR(std::hypot(circle.pose().x, circle.pose().y), 0.0, 1e-6);
  // a duration that is not a whole number of steps
  KinematicUnicycle odd(Pose2{});
  odd.advance({1.0, 0.0}, 1'234'567);
  EXPECT_NEAR(odd.pose().x, 1.234567e-3, 1e-15);
}

TEST(KinematicUnicycle, FirstOrderLagFollowsTheCommand) {
  const double tau = 0.2;
  KinematicUnicycle robot(Pose2{}, tau);
  robot.advance({1.0, 0.0}, kNsPerSecond);
  // distance under a lagged step: t - tau (1 - exp(-t / tau))
  EXPECT_NEAR(robot.pose().x, 1.0 - tau * (1.0 - std::exp(-1.0 / tau)), 1e-9);
  EXPECT_NEAR(robot.velocity().v, 1.0 - std::exp(-1.0 / tau), 1e-9);
  EXPECT_THROW(KinematicUnicycle(Pose2{}, -1.0), InvalidArgument);
}

TEST(ClosedLoop, CallsThePlantOnceAPeriodOverTheReference) {
  const HermitePath path({{Vec2(0, 0), 0.0}, {Vec2(3, 0), 0.0}}, 100.0);
  const ReferenceTrajectory ref =
      generateReference(path, 1.0, Pose2{}, NearIdentityParams{}, kNsPerSecond);
  TrackingParams params;
  params.rate_hz = 50.0;
  TimeNs expected_from = ref.startTime();
  int calls = 0;
  KinematicUnicycle robot(Pose2{});
  const ClosedLoopRun run =
      runClosedLoop(ref, params, Pose2{}, [&](const VelocityCommand& cmd, TimeNs from, TimeNs to) {
        EXPECT_EQ(from, expected_from);
        EXPECT_EQ(to - from, 20 * kNsPerMs);
        expected_from = to;
        ++calls;
        return robot.advance(cmd, to - from);
      });
  ASSERT_EQ(run.actual.size(), run.commands.size());
  EXPECT_EQ(static_cast<int>(run.actual.size()), calls + 1);
  EXPECT_EQ(run.actual.front().t_ns, ref.startTime());
  EXPECT_GE(run.actual.back().t_ns, ref.endTime());
  EXPECT_LT(run.actual.back().t_ns - ref.endTime(), 20 * kNsPerMs);
  EXPECT_LT(trackingRmse(run.actual, ref), 0.005);
}

TEST(ClosedLoop, TrackingErrorsPairByTime) {
  const ReferenceTrajectory ref(
      {{0, Pose2{0, 0, 0}, 1.0, 0.0}, {10 * kNsPerMs, Pose2{0.01, 0, 0}, 1.0, 0.0}}, 100.0, {});
  const std::vector<TimedPose2> actual{{0, Pose2{0, 0.3, 0}}, {5 * kNsPerMs, Pose2{0.005, 0.4, 0}}};
  const TrackingErrors e = trackingErrors(actual, ref);
  EXPECT_NEAR(e.rmse, std::sqrt((0.09 + 0.16) / 2.0), 1e-12);
  EXPECT_NEAR(e.max, 0.4, 1e-12);
  EXPECT_NEAR(e.final, 0.4, 1e-12);
  EXPECT_EQ(e.count, 2u);
  EXPECT_THROW(trackingErrors({}, ref), InvalidArgument);
}

TEST(ClosedLoop, InitialOffsetDecaysBelowTwoCentimetres) {
  // s1 at 0.5 m/s; the robot starts 0.3 m to the side of the start pose, turned by 20 deg
  const TrajectorySpec spec =
      loadTrajectorySpec("s1", std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs");
  const ControllerParams params;
  const DesiredTrajectory desired = makeDesiredTrajectory(spec, 0.5, params);
  const Pose2 start = startPoseWorld(spec) * Pose2{0.0, 0.3, degToRad(20.0)};
  KinematicUnicycle robot(start);
  const ClosedLoopRun run = runClosedLoop(desired.reference, params.tracking, start, robot.plant());
  const TrackingErrors all = trackingErrors(run.actual, desired.reference);
  EXPECT_NEAR(all.max, 0.3, 0.05);  // the error starts at 0.3 m
  // after 10 s the error stays below 2 cm to the end
  const std::vector<TimedPose2> settled(run.actual.begin() + 1000, run.actual.end());
  ASSERT_EQ(settled.front().t_ns, 10 * kNsPerSecond);
  const TrackingErrors late = trackingErrors(settled, desired.reference);
  EXPECT_LT(late.max, 0.02);
  EXPECT_LT(late.final, 0.005);
}

TEST(ClosedLoop, IsDeterministic) {
  const HermitePath path({{Vec2(0, 0), 0.0}, {Vec2(4, 2), 1.0}}, 100.0);
  const auto hash = [&] {
    const ReferenceTrajectory ref = generateReference(path, 1.0, Pose2{}, NearIdentityParams{});
    KinematicUnicycle robot(Pose2{0.1, 0.1, 0.1}, 0.05);
    const ClosedLoopRun run = runClosedLoop(ref, TrackingParams{}, robot.pose(), robot.plant());
    std::string bytes;
    for (const TimedPose2& p : run.actual) {
      bytes.append(reinterpret_cast<const char*>(&p.T_w_b), sizeof p.T_w_b);
    }
    return std::hash<std::string>{}(bytes);
  };
  EXPECT_EQ(hash(), hash());
}

}  // namespace
}  // namespace clb::control
