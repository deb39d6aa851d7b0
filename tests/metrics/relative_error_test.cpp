#include "clbench/metrics/relative_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clbench/core/error.hpp"

namespace clb::metrics {
namespace {

// a straight path along x; 0.125 m steps keep the travelled distances exact
Trajectory straight(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i)
    t.push_back({i * 10 * kNsPerMs, makeSE3(Mat3::Identity(), Vec3(0.125 * i, 0, 0))});
  return t;
}

Association identityPairs(std::size_t n) {
  Association a;
  for (std::size_t i = 0; i < n; ++i) a.pairs.emplace_back(i, i);
  return a;
}

TEST(RelativeError, ScaleDriftOfTwoPercentGivesTwoPercent) {
  const Trajectory ref = straight(241);  // 30 m
  Trajectory est = ref;
  for (StampedPose& p : est) p.T_w_b.translation() *= 1.02;
  const auto stats = relativeErrors(ref, est, identityPairs(ref.size()), {1, 2, 5, 10});
  ASSERT_EQ(stats.size(), 4u);
  for (const RelativeErrorStats& s : stats) {
    EXPECT_NEAR(s.trans_mean_percent, 2.0, 1e-9) << s.segment_m;
    EXPECT_NEAR(s.trans_rmse_m, 0.02 * s.segment_m, 1e-9) << s.segment_m;
    EXPECT_NEAR(s.rot_mean_deg, 0.0, 1e-9);
    // every start with a full segment ahead of it: 241 - 8 d samples
    EXPECT_EQ(s.count, static_cast<std::size_t>(241 - 8 * s.segment_m)) << s.segment_m;
  }
  EXPECT_EQ(stats[2].segment_m, 5.0);
}

TEST(RelativeError, HeadingDriftPerMetreGivesRotationErrorPerSegment) {
  const Trajectory ref = straight(241);
  Trajectory est = ref;
  const double rate_deg_per_m = 0.5;
  for (StampedPose& p : est)
    p.T_w_b.linear() = rotationFromYaw(degToRad(rate_deg_per_m * p.T_w_b.translation().x()));
  const auto stats = relativeErrors(ref, est, identityPairs(ref.size()), {2, 10});
  EXPECT_NEAR(stats[0].rot_mean_deg, 1.0, 1e-9);
  EXPECT_NEAR(stats[0].yaw_mean_deg, 1.0, 1e-9);
  EXPECT_NEAR(stats[1].rot_mean_deg, 5.0, 1e-9);
}

TEST(RelativeError, IgnoresARigidOffsetOfTheEstimate) {
  Trajectory ref;
  for (int i = 0; i < 300; ++i) {
    const double s = 0.02 * i;
    ref.push_back({i * kNsPerMs, makeSE3(rotationFromYaw(s + kPi / 2),
                                         Vec3(3 * std::cos(s), 3 * std::sin(s), 0))});
  }
  const SE3 offset = makeSE3(rotationFromRollPitchYaw(0.1, 0.2, 1.0), Vec3(5, -1, 2));
  Trajectory est = ref;
  for (StampedPose& p : est) p.T_w_b = offset * p.T_w_b;
  for (const RelativeErrorStats& s : relativeErrors(ref, est, identityPairs(ref.size()), {1, 5})) {
    EXPECT_GT(s.count, 0u);
    EXPECT_LT(s.trans_rmse_m, 1e-9);
    EXPECT_LT(s.rot_mean_deg, 1e-6);
  }
}

TEST(RelativeError, SegmentsLongerThanThePathAreEmpty) {
  const Trajectory ref = straight(9);  // 1 m
  const auto stats = relativeErrors(ref, ref, identityPairs(ref.size()), {1, 2});
  EXPECT_EQ(stats[0].count, 1u);
  EXPECT_EQ(stats[1].count, 0u);
  EXPECT_EQ(stats[1].trans_rmse_m, 0.0);
  EXPECT_THROW(relativeErrors(ref, ref, identityPairs(ref.size()), {0.0}), InvalidArgument);
  Association bad = identityPairs(3);
  bad.pairs[1].second = 99;
  EXPECT_THROW(relativeErrors(ref, ref, bad, {1}), InvalidArgument);
}

TEST(RelativeError, TravelledDistanceOfASquare) {
  Trajectory square;
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(2, 2, 0), Vec3(0, 2, 0), Vec3(0, 0, 0)})
    square.push_back({static_cast<TimeNs>(square.size()), makeSE3(Mat3::Identity(), p)});
  EXPECT_DOUBLE_EQ(travelledDistance(square), 8.0);
  EXPECT_EQ(travelledDistance({}), 0.0);
}

}  // namespace
}  // namespace clb::metrics
