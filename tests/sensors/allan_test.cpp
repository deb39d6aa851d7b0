#include "clbench/sensors/allan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "clbench/core/error.hpp"
#include "clbench/core/random.hpp"

namespace clb::sensors {
namespace {

TEST(AllanDeviation, AlternatingSignalHasTheHandComputedValue) {
  std::vector<double> y;
  for (int k = 0; k < 101; ++k) y.push_back(k % 2);
  const std::vector<AllanPoint> points = allanDeviation(y, 1.0);
  ASSERT_FALSE(points.empty());
  EXPECT_EQ(points.front().m, 1);
  EXPECT_EQ(points.front().tau_s, 1.0);
  // adjacent differences are +-1: sigma^2 = 1/2
  EXPECT_NEAR(points.front().adev, std::sqrt(0.5), 1e-12);
  // at m = 2 the cluster means are all 1/2: zero
  EXPECT_EQ(points[1].m, 2);
  EXPECT_NEAR(points[1].adev, 0.0, 1e-12);
  EXPECT_LE(points.back().m, 50);
}

TEST(AllanDeviation, WhiteNoiseFollowsTheMinusHalfLine) {
  Rng rng(11);
  const double density = 0.01;
  const double rate_hz = 100.0;
  std::vector<double> y;
  for (int k = 0; k < 200000; ++k) y.push_back(density * std::sqrt(rate_hz) * rng.gaussian());
  const std::vector<AllanPoint> points = allanDeviation(y, 1.0 / rate_hz);
  const AllanNoiseReading reading = readAllanNoise(points, 2000.0);
  EXPECT_NEAR(reading.white_density / density, 1.0, 0.03);
  const AllanLine line = fitAllanLine(points, -0.5, 0.01, 1.0);
  EXPECT_GT(line.points_used, 10);
  EXPECT_NEAR(line.at(1.0) / density, 1.0, 0.03);
}

TEST(AllanDeviation, RandomWalkFollowsThePlusHalfLine) {
  Rng rng(12);
  const double k_density = 1e-3;
  const double dt = 0.1;
  std::vector<double> y;
  double b = 0.0;
  for (int k = 0; k < 200000; ++k) {
    b += k_density * std::sqrt(dt) * rng.gaussian();
    y.push_back(b);
  }
  const AllanLine line = fitAllanLine(allanDeviation(y, dt), 0.5, 1.0, 2000.0);
  EXPECT_NEAR(line.at(3.0) / k_density, 1.0, 0.1);
}

TEST(AllanDeviation, PoolingIsTheRmsOfTheCurves) {
  std::vector<double> a, b;
  for (int k = 0; k < 50; ++k) {
    a.push_back(k % 2);
    b.push_back(2.0 * (k % 2));
  }
  const auto pooled = poolAllanCurves({allanDeviation(a, 1.0), allanDeviation(b, 1.0)});
  EXPECT_NEAR(pooled.front().adev, std::sqrt((0.5 + 2.0) / 2.0), 1e-12);
}

TEST(AllanDeviation, EmptyRangeGivesNoLineAndShortInputThrows) {
  std::vector<double> y = {1.0, 2.0, 3.0, 4.0, 5.0};
  const AllanLine line = fitAllanLine(allanDeviation(y, 1.0), 0.5, 100.0, 200.0);
  EXPECT_EQ(line.points_used, 0);
  EXPECT_TRUE(std::isnan(line.at(3.0)));
  EXPECT_THROW(allanDeviation(std::vector<double>{1.0, 2.0}, 1.0), InvalidArgument);
}

}  // namespace
}  // namespace clb::sensors
