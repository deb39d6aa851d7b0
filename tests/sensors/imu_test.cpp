#include "clbench/sensors/imu.hpp"

#include <gtest/gtest.h>

#include "common/imu_fixtures.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace clb::sensors {
namespace {

ImuParams silent(double rate_hz = 200.0) { return clb::testing::noiseFreeImu(rate_hz); }

struct Stats {
  double mean = 0.0;
  double stddev = 0.0;
};
Stats statsOf(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.stddev += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(s.stddev / static_cast<double>(x.size() - 1));
  return s;
}

const ImuSample kStill{.t_ns = 0, .gyro = Vec3::Zero(), .accel = Vec3(0.0, 0.0, 9.8)};

TEST(IdealImuSample, ConstantTwistReadsExactly) {
  const double dt = 0.005;
  const Vec3 omega_b(0.1, -0.2, 0.9);
  const Vec3 a_w(0.3, -0.1, 0.0);
  dynamics::FrameState prev;
  prev.T_w_f = makeSE3(rotationFromYaw(0.4), Vec3(1.0, 2.0, 0.1));
  prev.v_w = Vec3(0.5, 0.0, 0.0);
  dynamics::FrameState curr = prev;
  curr.t_ns = 5 * kNsPerMs;
  curr.T_w_f.linear() = prev.R_w_f() * expSO3(omega_b * dt);
  curr.v_w = prev.v_w + a_w * dt;
  const ImuSample s = idealImuSample(prev, curr, 9.8);
  EXPECT_EQ(s.t_ns, curr.t_ns);
  EXPECT_LT((s.gyro - omega_b).norm(), 1e-12);
  const Mat3 R_mid = prev.R_w_f() * expSO3(0.5 * omega_b * dt);
  EXPECT_LT((s.accel - R_mid.transpose() * (a_w + Vec3(0.0, 0.0, 9.8))).norm(), 1e-12);
}

TEST(IdealImuSample, AtRestReadsGravityUp) {
  dynamics::FrameState prev;
  prev.T_w_f = makeSE3(rotationFromYaw(2.0), Vec3(0.0, 0.0, 0.0));
  dynamics::FrameState curr = prev;
  curr.t_ns = 10 * kNsPerMs;
  EXPECT_LT((idealImuSample(prev, curr, 9.8).accel - Vec3(0.0, 0.0, 9.8)).norm(), 1e-14);
  EXPECT_LT(idealImuSample(prev, curr, 9.8).gyro.norm(), 1e-14);
  EXPECT_LT((instantaneousImuSample(curr, 9.8).accel - Vec3(0.0, 0.0, 9.8)).norm(), 1e-14);
}

TEST(ImuNoiseModel, SilentModelPassesTheTruthThrough) {
  ImuNoiseModel noise(silent(), RandomStreams(1));
  const ImuSample ideal{.t_ns = 7, .gyro = Vec3(0.1, 0.2, 0.3), .accel = Vec3(1.0, 2.0, 9.0)};
  const ImuSample y = noise.apply(ideal);
  EXPECT_EQ(y.t_ns, 7);
  EXPECT_EQ(y.gyro, ideal.gyro);
  EXPECT_EQ(y.accel, ideal.accel);
}

TEST(ImuNoiseModel, WhiteNoiseHasTheDiscreteSigmaOfTheDensity) {
  ImuParams p = silent(200.0);
  p.gyroscope_noise_density = 4e-4;
  p.accelerometer_noise_density = 2e-3;
  ImuNoiseModel noise(p, RandomStreams(2));
  std::vector<double> gx, az;
  for (int k = 0; k < 100000; ++k) {
    const ImuSample y = noise.apply(kStill);
    gx.push_back(y.gyro.x());
    az.push_back(y.accel.z());
  }
  EXPECT_NEAR(statsOf(gx).stddev / (4e-4 * std::sqrt(200.0)), 1.0, 0.01);
  EXPECT_NEAR(statsOf(az).stddev / (2e-3 * std::sqrt(200.0)), 1.0, 0.01);
  EXPECT_NEAR(statsOf(az).mean, 9.8, 1e-3);
}

TEST(ImuNoiseModel, RandomWalkStepsByDensityTimesSqrtDt) {
  ImuParams p = silent(100.0);
  p.gyroscope_random_walk = 3e-4;
  p.accelerometer_random_walk = 8e-3;
  ImuNoiseModel noise(p, RandomStreams(3));
  std::vector<double> dg, da;
  ImuSample last = noise.apply(kStill);
  for (int k = 0; k < 50000; ++k) {
    const Vec3 bias_before = noise.gyroBias();
    const ImuSample y = noise.apply(kStill);
    EXPECT_EQ(y.gyro, bias_before);  // the reading carries the reported bias
    dg.push_back(y.gyro.y() - last.gyro.y());
    da.push_back(y.accel.x() - last.accel.x());
    last = y;
  }
  EXPECT_NEAR(statsOf(dg).stddev / (3e-4 * std::sqrt(0.01)), 1.0, 0.02);
  EXPECT_NEAR(statsOf(da).stddev / (8e-3 * std::sqrt(0.01)), 1.0, 0.02);
}

TEST(ImuNoiseModel, GaussMarkovBiasIsStationaryWithTheExpectedVariance) {
  ImuParams p = silent(200.0);
  p.gyroscope_random_walk = 1.0;
  p.gyroscope_bias_correlation_time = 0.5;  // s; stationary sigma = rw sqrt(tau / 2) = 0.5
  ImuNoiseModel noise(p, RandomStreams(4));
  std::vector<double> b;
  for (int k = 0; k < 400000; ++k) b.push_back(noise.apply(kStill).gyro.z());
  const Stats s = statsOf(b);
  EXPECT_NEAR(s.stddev, 0.5, 0.025);
  EXPECT_NEAR(s.mean, 0.0, 0.05);
  double lag1 = 0.0;
  for (std::size_t k = 1; k < b.size(); ++k) lag1 += (b[k] - s.mean) * (b[k - 1] - s.mean);
  lag1 /= static_cast<double>(b.size() - 1) * s.stddev * s.stddev;
  EXPECT_NEAR(lag1, std::exp(-0.005 / 0.5), 2e-3);
}

TEST(ImuNoiseModel, TurnOnBiasIsConstantInARunAndVariesAcrossSeeds) {
  ImuParams p = silent();
  p.gyroscope_turn_on_bias_sigma = 0.01;
  p.accelerometer_turn_on_bias_sigma = 0.2;
  std::vector<double> gyro_bias, accel_bias;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    ImuNoiseModel noise(p, RandomStreams(seed));
    const ImuSample a = noise.apply(kStill);
    const ImuSample b = noise.apply(kStill);
    ASSERT_EQ(a.gyro, b.gyro);
    ASSERT_EQ(a.gyro, noise.gyroBias());
    gyro_bias.push_back(a.gyro.x());
    accel_bias.push_back(a.accel.y());
  }
  EXPECT_NEAR(statsOf(gyro_bias).stddev, 0.01, 0.001);
  EXPECT_NEAR(statsOf(accel_bias).stddev, 0.2, 0.02);
}

TEST(ImuNoiseModel, QuantizesThenSaturates) {
  ImuParams p = silent();
  p.gyroscope_saturation = 1.0;
  p.gyroscope_resolution = 0.3;
  p.accelerometer_saturation = 20.0;
  p.accelerometer_resolution = 0.25;
  ImuNoiseModel noise(p, RandomStreams(5));
  const ImuSample y =
      noise.apply({.t_ns = 0, .gyro = Vec3(5.0, -0.44, 0.46), .accel = Vec3(-50.0, 0.1, 9.8)});
  EXPECT_EQ(y.gyro.x(), 1.0);  // 5.1 after quantization, clamped to the range
  EXPECT_NEAR(y.gyro.y(), -0.3, 1e-15);
  EXPECT_NEAR(y.gyro.z(), 0.6, 1e-15);
  EXPECT_EQ(y.accel.x(), -20.0);
  EXPECT_EQ(y.accel.y(), 0.0);
  EXPECT_EQ(y.accel.z(), 9.75);
}

TEST(ImuNoiseModel, EachTermDrawsFromItsOwnStream) {
  ImuParams p;  // adis16448 defaults
  ImuParams louder_accel = p;
  louder_accel.accelerometer_noise_density *= 10.0;
  louder_accel.accelerometer_random_walk *= 10.0;
  louder_accel.accelerometer_turn_on_bias_sigma = 0.1;
  ImuNoiseModel a(p, RandomStreams(9));
  ImuNoiseModel b(louder_accel, RandomStreams(9));
  ImuNoiseModel c(p, RandomStreams(10));
  bool accel_differs = false;
  bool seed_differs = false;
  for (int k = 0; k < 100; ++k) {
    const ImuSample ya = a.apply(kStill);
    const ImuSample yb = b.apply(kStill);
    const ImuSample yc = c.apply(kStill);
    ASSERT_EQ(ya.gyro, yb.gyro);  // gyro untouched by the accelerometer's terms
    accel_differs |= ya.accel != yb.accel;
    seed_differs |= ya.gyro != yc.gyro;
  }
  EXPECT_TRUE(accel_differs);
  EXPECT_TRUE(seed_differs);
}

TEST(Imu, SamplesOnItsRateScheduleAndIsDeterministic) {
  const auto run = [](std::uint64_t seed) {
    Imu imu(ImuParams{}, 9.8, RandomStreams(seed), 3 * kNsPerMs);
    std::string bytes;
    dynamics::FrameState s;
    for (int k = 0; k < 50; ++k) {
      s.t_ns = imu.nextSampleTime();
      EXPECT_EQ(s.t_ns, 3 * kNsPerMs + k * 5 * kNsPerMs);
      const ImuReading r = imu.sample(s);
      bytes.append(reinterpret_cast<const char*>(r.measured.gyro.data()), 3 * sizeof(double));
      bytes.append(reinterpret_cast<const char*>(r.measured.accel.data()), 3 * sizeof(double));
    }
    return stableHash(bytes);
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

TEST(ImuDeathTest, RefusesASampleOffItsSchedule) {
  Imu imu(ImuParams{}, 9.8, RandomStreams(1));
  dynamics::FrameState s;
  s.t_ns = 1;
  EXPECT_DEATH(imu.sample(s), "expected 0");
}

}  // namespace
}  // namespace clb::sensors
