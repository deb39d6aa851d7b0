#include "clbench/control/near_identity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::control {
namespace {

HermitePath straightPath(double length) {
  return HermitePath({{Vec2(0, 0), 0.0}, {Vec2(length, 0), 0.0}}, 100.0);
}

HermitePath turningPath() {
  return HermitePath(
      {{Vec2(0, 0), 0.0}, {Vec2(6, 0), 0.0}, {Vec2(9, 3), kPi / 2}, {Vec2(6, 6), kPi}}, 100.0);
}

// every sample obeys the generator's limits, to a small integration tolerance
void expectWithinLimits(const ReferenceTrajectory& ref, const NearIdentityParams& p) {
  const double dt = 1.0 / p.output_rate_hz;
  const auto& s = ref.samples();
  for (std::size_t k = 1; k < s.size(); ++k) {
    ASSERT_LE(std::abs(s[k].v), p.v_max + 1e-12) << k;
    ASSERT_LE(std::abs(s[k].w), p.w_max + 1e-12) << k;
    ASSERT_LE(std::abs(s[k].v - s[k - 1].v), p.a_max * dt + 1e-9) << k;
    ASSERT_LE(std::abs(s[k].w - s[k - 1].w), p.w_dot_max * dt + 1e-9) << k;
    // the pose moves with the recorded velocities (unicycle, no side slip)
    const double step =
        std::hypot(s[k].T_w_b.x - s[k - 1].T_w_b.x, s[k].T_w_b.y - s[k - 1].T_w_b.y);
    ASSERT_NEAR(step, 0.5 * std::abs(s[k].v + s[k - 1].v) * dt, 0.5 * p.a_max * dt * dt + 1e-9)
        << k;
  }
}

TEST(NearIdentity, StraightPathStartsAtRestAndStopsAtTheEnd) {
  const NearIdentityParams p;
  const ReferenceTrajectory ref = generateReference(straightPath(10.0), 1.0, Pose2{}, p);
  const auto& s = ref.samples();
  EXPECT_EQ(s.front().t_ns, 0);
  EXPECT_EQ(s[1].t_ns, 10 * kNsPerMs);  // 100 Hz
  EXPECT_EQ(s.front().v, 0.0);
  EXPECT_TRUE(ref.summary().converged);
  EXPECT_EQ(ref.summary().carrot_end_ns, 10 * kNsPerSecond);
  EXPECT_GT(ref.endTime(), ref.summary().carrot_end_ns);
  // arrived: the virtual point (epsilon ahead) is at the end
  const ReferenceState& last = s.back();
  EXPECT_NEAR(last.T_w_b.x + p.epsilon, 10.0, 2 * p.settle_position_tolerance);
  EXPECT_LE(std::abs(last.v), p.settle_speed_tolerance);
  double max_abs_y = 0.0, max_v = 0.0;
  for (const ReferenceState& r : s) {
    max_abs_y = std::max(max_abs_y, std::abs(r.T_w_b.y));
    max_v = std::max(max_v, r.v);
  }
  EXPECT_LT(max_abs_y, 1e-9);
  EXPECT_GT(max_v, 0.95);  // reaches the carrot's speed
  expectWithinLimits(ref, p);
}

TEST(NearIdentity, RespectsTheLimitsOnACurvedPathAtHighSpeed) {
  const NearIdentityParams p;
  const ReferenceTrajectory ref = generateReference(turningPath(), 1.5, Pose2{}, p);
  expectWithinLimits(ref, p);
  double max_v = 0.0, max_w = 0.0;
  for (const ReferenceState& r : ref.samples()) {
    max_v = std::max(max_v, std::abs(r.v));
    max_w = std::max(max_w, std::abs(r.w));
  }
  EXPECT_NEAR(max_v, p.v_max, 1e-9);  // the limits are active, not loose
  EXPECT_NEAR(max_w, p.w_max, 1e-9);
}

TEST(NearIdentity, SlowCarrotIsFollowedClosely) {
  // at a walking pace no limit is active after the start and the virtual point stays
  // near the carrot: the reference is close to the path
  const HermitePath path = turningPath();
  const ReferenceTrajectory ref = generateReference(path, 0.2, Pose2{}, NearIdentityParams{});
  EXPECT_LT(ref.summary().max_carrot_distance, 0.15);
  EXPECT_NEAR(ref.pathLength(), path.length(), 0.02 * path.length());
}

TEST(NearIdentity, TimeOffsetShiftsTheReferenceOnly) {
  const HermitePath path = turningPath();
  const ReferenceTrajectory a = generateReference(path, 1.0, Pose2{}, NearIdentityParams{});
  const ReferenceTrajectory b =
      generateReference(path, 1.0, Pose2{}, NearIdentityParams{}, 10 * kNsPerSecond);
  ASSERT_EQ(a.samples().size(), b.samples().size());
  for (std::size_t k = 0; k < a.samples().size(); k += 97) {
    EXPECT_EQ(b.samples()[k].t_ns, a.samples()[k].t_ns + 10 * kNsPerSecond);
    EXPECT_EQ(b.samples()[k].T_w_b.x, a.samples()[k].T_w_b.x);
    EXPECT_EQ(b.samples()[k].w, a.samples()[k].w);
  }
}

TEST(NearIdentity, IsDeterministic) {
  const HermitePath path = turningPath();
  const auto hash = [&] {
    return std::hash<std::string>{}(
        formatTum(generateReference(path, 1.0, Pose2{}, NearIdentityParams{})));
  };
  EXPECT_EQ(hash(), hash());
}

double maxX(const ReferenceTrajectory& ref) {
  double x = -1e300;
  for (const ReferenceState& r : ref.samples()) x = std::max(x, r.T_w_b.x);
  return x;
}

TEST(NearIdentity, CarrotRampAvoidsTheOvershootAtTheEnd) {
  const HermitePath path = straightPath(10.0);
  NearIdentityParams p;
  // a carrot at full speed from start to end: the robot lags, then overshoots the end
  const ReferenceTrajectory jump = generateReference(path, 1.0, Pose2{}, p);
  EXPECT_GT(jump.summary().max_carrot_distance, 0.5);
  EXPECT_GT(maxX(jump), 10.5);
  p.carrot_acceleration = p.a_max;
  const ReferenceTrajectory ramp = generateReference(path, 1.0, Pose2{}, p);
  EXPECT_LT(ramp.summary().max_carrot_distance, 0.25);
  EXPECT_LT(maxX(ramp), 10.2);
  expectWithinLimits(ramp, p);
  // trapezoid: L / v + v / a
  EXPECT_EQ(ramp.summary().carrot_end_ns, fromSeconds(10.0 / 1.0 + 1.0 / p.a_max));
  // triangle on a path too short to reach the speed: 2 sqrt(L / a)
  const ReferenceTrajectory short_ramp = generateReference(straightPath(1.0), 1.5, Pose2{}, p);
  EXPECT_EQ(short_ramp.summary().carrot_end_ns, fromSeconds(2.0 * std::sqrt(1.0 / p.a_max)));
  EXPECT_TRUE(short_ramp.summary().converged);
}

TEST(NearIdentity, EndsAtTheTimeLimitWhenItCannotSettle) {
  NearIdentityParams p;
  p.settle_time_limit = 1.0;
  const ReferenceTrajectory ref = generateReference(straightPath(5.0), 1.0, Pose2{}, p);
  EXPECT_FALSE(ref.summary().converged);
  EXPECT_EQ(ref.endTime(), 6 * kNsPerSecond);
}

TEST(NearIdentity, RejectsBadArguments) {
  const HermitePath path = straightPath(5.0);
  EXPECT_THROW(generateReference(path, 0.0, Pose2{}, NearIdentityParams{}), InvalidArgument);
  NearIdentityParams p;
  p.lambda0 = p.epsilon;
  EXPECT_THROW(generateReference(path, 1.0, Pose2{}, p), InvalidArgument);
}

}  // namespace
}  // namespace clb::control
