#include "clbench/control/tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace clb::control {
namespace {

ReferenceState at(const Pose2& pose, double v, double w) { return {0, pose, v, w}; }

TEST(Tracking, NoErrorGivesTheFeedforward) {
  const Pose2 pose{3.0, -2.0, 2.5};
  const VelocityCommand cmd = trackingCommand(pose, at(pose, 0.7, -0.3), TrackingParams{});
  EXPECT_NEAR(cmd.v, 0.7, 1e-12);
  EXPECT_NEAR(cmd.w, -0.3, 1e-12);
}

TEST(Tracking, ErrorIsTakenInTheBodyFrame) {
  TrackingParams p;
  p.k_x = 2.0;
  p.k_y = 3.0;
  p.k_theta = 5.0;
  // robot facing world +y; desired 0.4 m ahead of it (world +y) and 0.1 m to its left (world -x)
  const Pose2 robot{1.0, 1.0, kPi / 2};
  const VelocityCommand ahead = trackingCommand(robot, at(Pose2{0.9, 1.4, kPi / 2}, 0.5, 0.1), p);
  EXPECT_NEAR(ahead.v, 2.0 * 0.4 + 0.5, 1e-12);
  EXPECT_NEAR(ahead.w, 3.0 * 0.1 + 0.1, 1e-12);
  // heading error only, across the +-pi seam: desired is 0.2 rad counter-clockwise
  const VelocityCommand turn =
      trackingCommand(Pose2{0, 0, kPi - 0.1}, at(Pose2{0, 0, -kPi + 0.1}, 0.0, 0.0), p);
  EXPECT_NEAR(turn.v, 0.0, 1e-12);
  EXPECT_NEAR(turn.w, 5.0 * 0.2, 1e-9);
}

TEST(Tracking, SaturatesOnlyWhenAsked) {
  TrackingParams p;
  const ReferenceState far = at(Pose2{5.0, 5.0, 0.0}, 1.0, 0.0);
  const VelocityCommand free = trackingCommand(Pose2{}, far, p);
  EXPECT_NEAR(free.v, 6.0, 1e-12);
  EXPECT_NEAR(free.w, 5.0, 1e-12);
  p.saturate = true;
  const VelocityCommand clamped = trackingCommand(Pose2{}, far, p);
  EXPECT_EQ(clamped.v, p.v_max);
  EXPECT_EQ(clamped.w, p.w_max);
  const VelocityCommand negative =
      trackingCommand(Pose2{}, at(Pose2{-5.0, -5.0, 0.0}, 0.0, 0.0), p);
  EXPECT_EQ(negative.v, -p.v_max);
  EXPECT_EQ(negative.w, -p.w_max);
}

TEST(Tracking, UsesTheDesiredStateAtTheFeedbackTimeStamp) {
  const ReferenceTrajectory ref(
      {{0, Pose2{0, 0, 0}, 1.0, 0.0}, {10 * kNsPerMs, Pose2{0.01, 0, 0}, 1.0, 0.0}}, 100.0, {});
  // a pose stamped 5 ms, exactly on the interpolated reference: pure feedforward
  const VelocityCommand cmd =
      trackingCommand(Pose2{0.005, 0, 0}, 5 * kNsPerMs, ref, TrackingParams{});
  EXPECT_NEAR(cmd.v, 1.0, 1e-12);
  EXPECT_NEAR(cmd.w, 0.0, 1e-12);
}

}  // namespace
}  // namespace clb::control
