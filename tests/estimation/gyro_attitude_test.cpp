// The gyro-only orientation (the orb/gf heading prior's reference): exact integration of
// known rates, and a std dev that matches the simulated IMU's heading error.
#include <gtest/gtest.h>

#include <cmath>

#include "clbench/core/random.hpp"
#include "clbench/estimation/gyro_attitude.hpp"
#include "clbench/sensors/imu.hpp"
#include "common/motion_fixtures.hpp"

namespace clb::estimation {
namespace {

constexpr TimeNs kPeriod = 5'000'000;  // 200 Hz

double angleBetween(const Mat3& a, const Mat3& b) { return logSO3(a.transpose() * b).norm(); }

TEST(GyroAttitude, IntegratesAConstantRateExactlyWithTheStartBiasRemoved) {
  const Mat3 R0 = expSO3(Vec3(0.1, -0.2, 0.7));
  const Vec3 rate(0.05, -0.1, 0.4), bias(0.01, -0.02, 0.003);
  GyroAttitude g;
  g.initialize(0, R0, bias);
  for (int k = 1; k <= 2000; ++k) g.addGyro(k * kPeriod, rate + bias);  // 10 s
  const auto expected = [&](TimeNs t) { return Mat3(R0 * expSO3(rate * toSeconds(t))); };
  EXPECT_LT(angleBetween(g.at(2000 * kPeriod), expected(2000 * kPeriod)), 1e-9);
  EXPECT_LT(
      angleBetween(g.at(1999 * kPeriod + kPeriod / 2), expected(1999 * kPeriod + kPeriod / 2)),
      1e-9);  // between readings
  EXPECT_LT(angleBetween(g.at(2010 * kPeriod), expected(2010 * kPeriod)), 1e-9);  // past the newest
  g.addGyro(2000 * kPeriod, Vec3(5.0, 0.0, 0.0));  // not after the newest: ignored
  EXPECT_LT(angleBetween(g.at(2000 * kPeriod), expected(2000 * kPeriod)), 1e-9);
  // before the kept history: the oldest kept state, about kHistoryS back
  const TimeNs oldest = 2000 * kPeriod - static_cast<TimeNs>(GyroAttitude::kHistoryS * 1e9);
  EXPECT_LT(angleBetween(g.at(0), expected(oldest)), 0.4 * 0.01);
}

TEST(GyroAttitude, ItsSigmaGrowsWithTheWhiteNoiseAndTheBiasWalk) {
  GyroAttitude g;
  g.initialize(1'000'000'000, Mat3::Identity(), Vec3::Zero());
  ImuNoise adis;  // 4e-4 rad/s/sqrt(Hz), 3e-6 rad/s^2/sqrt(Hz)
  EXPECT_EQ(g.sigmaRad(1'000'000'000, adis), 0.0);
  const double t = 100.0;
  const double expected = std::sqrt(4e-4 * 4e-4 * t + 3e-6 * 3e-6 * t * t * t / 3.0);
  EXPECT_NEAR(g.sigmaRad(1'000'000'000 + fromSeconds(t), adis), expected, 1e-12);
  EXPECT_NEAR(radToDeg(expected), 0.25, 0.01);  // the figure the header names
}

// Monte Carlo: the simulated IMU (white noise and bias random walk, the drifting bias
// starting at zero, as the episodes run it) on a figure eight; the integrated heading's
// error over the runs has the std dev sigmaRad gives.
TEST(GyroAttitude, ItsSigmaMatchesTheHeadingErrorOfTheSimulatedImu) {
  const testing::FigureEight path;
  sensors::ImuParams ip;
  ip.update_rate = 200.0;
  ip.gyroscope_noise_density = 4e-4;
  ip.gyroscope_random_walk = 3e-5;  // ten times the ADIS16448's, so both terms count at 60 s
  ImuNoise noise;
  noise.gyro_noise_density = ip.gyroscope_noise_density;
  noise.gyro_random_walk = ip.gyroscope_random_walk;
  constexpr int kRuns = 200, kSamples = 200 * 60;
  double sum_sq = 0.0;
  double sigma = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    sensors::Imu imu(ip, 9.81, RandomStreams(1000 + static_cast<std::uint64_t>(run)));
    GyroAttitude g;
    g.initialize(0, path.at(0).R_w_f(), Vec3::Zero());
    imu.sample(path.at(0));  // sample 0 has no interval
    dynamics::FrameState s;
    for (int k = 1; k <= kSamples; ++k) {
      s = path.at(imu.nextSampleTime());
      g.addGyro(s.t_ns, imu.sample(s).measured.gyro);
    }
    const double heading_error = logSO3(g.at(s.t_ns) * s.R_w_f().transpose()).z();
    sum_sq += heading_error * heading_error;
    sigma = g.sigmaRad(s.t_ns, noise);
  }
  const double rms = std::sqrt(sum_sq / kRuns);
  std::printf("heading error rms %.5f rad, sigma %.5f rad over %d runs\n", rms, sigma, kRuns);
  // 200 runs: the rms is within about +-10% of the true std dev (2 sigma)
  EXPECT_GT(rms, 0.8 * sigma);
  EXPECT_LT(rms, 1.2 * sigma);
}

}  // namespace
}  // namespace clb::estimation
