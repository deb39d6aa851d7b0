// Allan-deviation check of the IMU noise model on long simulated static records.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clbench/config/config.hpp"
#include "clbench/sensors/allan.hpp"
#include "clbench/sensors/imu.hpp"

namespace clb::sensors {
namespace {

constexpr double kRawSeconds = 3600.0;

/// A static record from the noise model alone (truth: no rotation, +g up). Keeps the
/// first `kRawSeconds` at the full rate (for the white noise) and 1 s means of the whole
/// record (for the random walk: the Allan deviation of 1 s means at tau = m s is the
/// overlapping estimator with clusters offset by whole seconds).
struct StaticRecord {
  double rate_hz = 0.0;
  double duration_s = 0.0;
  std::vector<double> raw[6];  // gyro x y z, accel x y z
  std::vector<double> mean[6];
};

StaticRecord recordStatic(const ImuParams& params, double hours, std::uint64_t seed) {
  ImuNoiseModel noise(params, RandomStreams(seed));
  StaticRecord rec;
  rec.rate_hz = params.update_rate;
  const auto per_second = static_cast<std::int64_t>(std::llround(params.update_rate));
  const auto seconds = static_cast<std::int64_t>(hours * 3600.0);
  rec.duration_s = static_cast<double>(seconds);
  const auto raw_samples = static_cast<std::int64_t>(kRawSeconds) * per_second;
  const ImuSample ideal{.t_ns = 0, .gyro = Vec3::Zero(), .accel = Vec3(0.0, 0.0, 9.8)};
  for (auto& r : rec.raw) r.reserve(static_cast<std::size_t>(raw_samples));
  for (auto& m : rec.mean) m.reserve(static_cast<std::size_t>(seconds));
  std::int64_t k = 0;
  for (std::int64_t s = 0; s < seconds; ++s) {
    double sum[6] = {0, 0, 0, 0, 0, 0};
    for (std::int64_t j = 0; j < per_second; ++j, ++k) {
      const ImuSample y = noise.apply(ideal);
      const double values[6] = {y.gyro.x(),  y.gyro.y(),  y.gyro.z(),
                                y.accel.x(), y.accel.y(), y.accel.z()};
      for (int c = 0; c < 6; ++c) {
        sum[c] += values[c];
        if (k < raw_samples) rec.raw[c].push_back(values[c]);
      }
    }
    for (int c = 0; c < 6; ++c) rec.mean[c].push_back(sum[c] / static_cast<double>(per_second));
  }
  return rec;
}

/// White density per axis within 5 %; bias random walk of the three axes pooled within 20 %.
void checkPreset(const std::string& preset, double hours) {
  ImuParams p;
  config::loadFile(std::string(CLBENCH_SOURCE_DIR) + "/configs/imus/" + preset + ".yaml", p);
  const StaticRecord rec = recordStatic(p, hours, 42);
  for (const bool gyro : {true, false}) {
    const char* sensor = gyro ? "gyroscope" : "accelerometer";
    const double n_true = gyro ? p.gyroscope_noise_density : p.accelerometer_noise_density;
    const double k_true = gyro ? p.gyroscope_random_walk : p.accelerometer_random_walk;
    std::vector<std::vector<AllanPoint>> slow_curves;
    for (int axis = 0; axis < 3; ++axis) {
      const int c = (gyro ? 0 : 3) + axis;
      const AllanNoiseReading white =
          readAllanNoise(allanDeviation(rec.raw[c], 1.0 / rec.rate_hz), kRawSeconds);
      slow_curves.push_back(allanDeviation(rec.mean[c], 1.0));
      const AllanNoiseReading slow = readAllanNoise(slow_curves.back(), rec.duration_s);
      const double n_err = white.white_density / n_true - 1.0;
      std::printf("%s %s axis %d: N %.4g (preset %.4g, %+.2f %%); K alone %.4g (%+.1f %%)\n",
                  preset.c_str(), sensor, axis, white.white_density, n_true, 100.0 * n_err,
                  slow.random_walk, 100.0 * (slow.random_walk / k_true - 1.0));
      EXPECT_LT(std::abs(n_err), 0.05) << preset << " " << sensor << " axis " << axis;
    }
    const AllanNoiseReading pooled = readAllanNoise(poolAllanCurves(slow_curves), rec.duration_s);
    const double k_err = pooled.random_walk / k_true - 1.0;
    std::printf(
        "%s %s pooled: K %.4g (preset %.4g, %+.1f %%), +1/2 line over %d points from %.0f s, "
        "tau_min %.0f s, record %.0f h\n",
        preset.c_str(), sensor, pooled.random_walk, k_true, 100.0 * k_err,
        pooled.random_walk_line.points_used, 5.0 * pooled.tau_min_s, pooled.tau_min_s, hours);
    EXPECT_GE(pooled.random_walk_line.points_used, 3) << preset << " " << sensor;
    EXPECT_LT(std::abs(k_err), 0.20) << preset << " " << sensor;
  }
}

TEST(AllanDeviation, Adis16448StaticRecordReadsThePresetDensities) {
  checkPreset("adis16448", 24.0);
}

TEST(AllanDeviation, Mpu6000StaticRecordReadsThePresetDensities) { checkPreset("mpu6000", 4.0); }

}  // namespace
}  // namespace clb::sensors
