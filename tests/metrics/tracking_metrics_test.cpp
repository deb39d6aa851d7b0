#include "clbench/metrics/tracking_metrics.hpp"

#include <gtest/gtest.h>

namespace clb::metrics {
namespace {

Trajectory line(TimeNs dt_ns, int n, double y_offset, TimeNs t0 = 0) {
  Trajectory t;
  for (int i = 0; i < n; ++i)
    t.push_back({t0 + i * dt_ns, makeSE3(Mat3::Identity(), Vec3(0.1 * i, y_offset, 0))});
  return t;
}

TEST(TrackingMetrics, PairsByNearestStampWithinTheLimit) {
  const Trajectory ref = line(10 * kNsPerMs, 100, 0.0);
  const Trajectory est = line(33 * kNsPerMs, 40, 0.3, 4 * kNsPerMs);
  const Association a = associate(ref, est, kDefaultMaxPairingDtNs);
  EXPECT_EQ(a.pairs.size() + a.unmatched, est.size());
  EXPECT_EQ(a.unmatched, 9u);  // est stamps after 0.99 s + 20 ms (i >= 31) have no partner
  for (const auto& [r, e] : a.pairs) EXPECT_LE(std::abs(ref[r].t_ns - est[e].t_ns), 5 * kNsPerMs);
}

/// Poses at the given stamps (ns); position x = the pose's index, to tell them apart.
Trajectory at(std::initializer_list<TimeNs> stamps_ns) {
  Trajectory t;
  for (const TimeNs s : stamps_ns) {
    t.push_back({s, makeSE3(Mat3::Identity(), Vec3(static_cast<double>(t.size()), 0, 0))});
  }
  return t;
}

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

TEST(TrackingMetrics, TheShorterTrajectoryIsMatchedAsEvoMatchesIt) {
  // evo's associate_trajectories: the estimate has more poses, so each reference pose
  // takes the nearest estimate stamp; estimate poses 1, 2 and 4 stay unpaired
  const Trajectory ref = at({0, 100, 200});
  const Trajectory est = at({0, 10, 90, 95, 300});
  const Association a = associate(ref, est, 50);
  EXPECT_EQ(a.pairs, (Pairs{{0, 0}, {1, 3}}));  // 200 is 100 ns from its nearest, 300
  EXPECT_EQ(a.unmatched, 3u);
  // as many poses (or fewer estimate poses): each estimate pose takes the nearest
  // reference stamp, and a reference pose serves several estimate poses
  const Association b = associate(at({0, 100, 200, 300}), at({10, 20, 290}), 50);
  EXPECT_EQ(b.pairs, (Pairs{{0, 0}, {0, 1}, {3, 2}}));
  EXPECT_EQ(b.unmatched, 0u);
  // the window is inclusive; a negative one pairs nothing
  EXPECT_EQ(associate(at({0}), at({50}), 50).pairs.size(), 1u);
  EXPECT_EQ(associate(at({0}), at({51}), 50).pairs.size(), 0u);
  EXPECT_EQ(associate(at({0}), at({0}), -1).unmatched, 1u);
}

TEST(TrackingMetrics, TiesAndRepeatedStampsGoToTheFirstPoseAsNumpysArgmin) {
  // reference 1 and 2 share a stamp; estimate 250 ns is as far from 0 as from 500, and
  // 750 as far from 500 as from 1000: argmin takes the first index of the minimum
  const Trajectory ref = at({0, 500, 500, 1000});
  const Association a = associate(ref, at({250, 500, 750}), 300);
  EXPECT_EQ(a.pairs, (Pairs{{0, 0}, {1, 1}, {1, 2}}));
  // the estimate has the repeated stamp and more poses: both reference poses take its first
  const Association b = associate(at({500, 1000}), at({0, 500, 500, 1000, 1001}), 10);
  EXPECT_EQ(b.pairs, (Pairs{{0, 1}, {1, 3}}));
  EXPECT_EQ(b.unmatched, 3u);
  // stamps far apart (no overflow in the difference)
  EXPECT_EQ(
      associate(at({-9'000'000'000'000'000'000}), at({9'000'000'000'000'000'000}), 1).pairs.size(),
      0u);
}

TEST(TrackingMetrics, RmseOfAConstantOffset) {
  const Trajectory ref = line(10 * kNsPerMs, 50, 0.0);
  const Trajectory est = line(10 * kNsPerMs, 50, 0.25);
  const auto a = associate(ref, est, kDefaultMaxPairingDtNs);
  const ErrorStats s = errorStats(positionErrors(ref, est, a));
  EXPECT_EQ(s.count, 50u);
  EXPECT_NEAR(s.rmse, 0.25, 1e-12);
  EXPECT_NEAR(s.median, 0.25, 1e-12);
  const ErrorStats m = errorStats({1, 2, 3, 10});
  EXPECT_DOUBLE_EQ(m.median, 2.5);
  EXPECT_DOUBLE_EQ(m.max, 10);
  EXPECT_NEAR(m.rmse, std::sqrt((1 + 4 + 9 + 100) / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(m.min, 1);
  // mean 4, deviations -3 -2 -1 6
  EXPECT_NEAR(m.std, std::sqrt((9 + 4 + 1 + 36) / 4.0), 1e-12);
}

TEST(TrackingMetrics, OrientationErrorInDegrees) {
  Trajectory ref{{0, SE3::Identity()}};
  Trajectory est{{0, makeSE3(rotationFromYaw(degToRad(5.0)), Vec3::Zero())}};
  const auto e = orientationErrorsDeg(ref, est, associate(ref, est, 0));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NEAR(e[0], 5.0, 1e-9);
}

TEST(TrackingMetrics, TrackLoss) {
  EXPECT_DOUBLE_EQ(trackLoss(60 * kNsPerSecond, 60 * kNsPerSecond), 0.0);
  EXPECT_DOUBLE_EQ(trackLoss(15 * kNsPerSecond, 60 * kNsPerSecond), 0.75);
  EXPECT_DOUBLE_EQ(trackLoss(0, 60 * kNsPerSecond), 1.0);
}

TEST(Trajectory, InterpolationAndNearest) {
  const Trajectory t = line(100, 3, 0.0);
  EXPECT_NEAR(interpolatePose(t, 150)->translation().x(), 0.15, 1e-12);
  EXPECT_FALSE(interpolatePose(t, 201).has_value());
  EXPECT_EQ(nearestSample(t, 140, 50).value(), 1u);
  EXPECT_FALSE(nearestSample(t, 260, 50).has_value());
}

}  // namespace
}  // namespace clb::metrics
