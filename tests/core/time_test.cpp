#include "clbench/core/time.hpp"

#include <gtest/gtest.h>

#include "clbench/core/error.hpp"

namespace clb {
namespace {

TEST(Time, SecondsRoundTrip) {
  EXPECT_EQ(fromSeconds(1.5), 1'500'000'000);
  EXPECT_EQ(fromSeconds(-0.25), -250'000'000);
  EXPECT_EQ(fromMilliseconds(30.0), 30'000'000);
  EXPECT_DOUBLE_EQ(toSeconds(2'000'000'001), 2.000000001);
  EXPECT_THROW(fromSeconds(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  EXPECT_THROW(fromSeconds(1e12), InvalidArgument);
}

TEST(RateSchedule, WholePeriodsAreExact) {
  const RateSchedule imu(200.0, 7);
  EXPECT_EQ(imu.at(0), 7);
  EXPECT_EQ(imu.at(1), 7 + 5'000'000);
  EXPECT_EQ(imu.at(200 * 3600), 7 + 3600 * kNsPerSecond);
}

TEST(RateSchedule, ThirtyHertzNeverDrifts) {
  const RateSchedule camera(30.0);
  // one hour of frames: exactly 3600 s at frame 108000, no accumulated rounding
  EXPECT_EQ(camera.at(30), kNsPerSecond);
  EXPECT_EQ(camera.at(108'000), 3600 * kNsPerSecond);
  EXPECT_EQ(camera.at(1), 33'333'333);
  EXPECT_EQ(camera.at(2), 66'666'666);
  // a floating-point accumulation of the period is off by microseconds after an hour
  double t = 0.0;
  for (int k = 0; k < 108'000; ++k) t += 1.0 / 30.0;
  EXPECT_NE(fromSeconds(t), camera.at(108'000));
}

TEST(RateSchedule, IndexLookupsInvertAt) {
  const RateSchedule camera(29.97, 1000);
  for (std::int64_t k : {0L, 1L, 2L, 17L, 1000L, 123457L}) {
    const TimeNs t = camera.at(k);
    EXPECT_EQ(camera.indexAtOrBefore(t), k);
    EXPECT_EQ(camera.indexAtOrBefore(t - 1), k - 1);
    EXPECT_EQ(camera.indexAtOrAfter(t), k);
    EXPECT_EQ(camera.indexAtOrAfter(t + 1), k + 1);
    EXPECT_EQ(camera.nextAfter(t), camera.at(k + 1));
  }
  EXPECT_EQ(camera.indexAtOrBefore(999), -1);
  EXPECT_EQ(camera.nextAfter(0), 1000);
}

TEST(RateSchedule, RejectsBadRates) {
  EXPECT_THROW(RateSchedule(0.0), InvalidArgument);
  EXPECT_THROW(RateSchedule(-5.0), InvalidArgument);
  EXPECT_THROW(RateSchedule(30.0001), InvalidArgument);
  EXPECT_NEAR(RateSchedule(29.97).periodSeconds(), 1.0 / 29.97, 1e-15);
}

}  // namespace
}  // namespace clb
