#pragma once
/// \file The IMU model the estimators assume: continuous-time noise densities (Kalibr
/// conventions) and gravity. Every estimator takes it from its context with
/// `imuNoiseOf` (estimator.hpp), which reads the experiment's IMU part, so all use the
/// episode's IMU the same way and no estimator writes a sensor's figures of its own.
#include "clbench/sensors/imu_params.hpp"

namespace clb::estimation {

struct ImuNoise {
  /// The densities of `imu` (an IMU part, configs/imus/) and `gravity` (m/s^2).
  static ImuNoise of(const sensors::ImuParams& imu, double gravity) {
    return {imu.gyroscope_noise_density, imu.accelerometer_noise_density, imu.gyroscope_random_walk,
            imu.accelerometer_random_walk, gravity};
  }
  // defaults: the IMU part's defaults (sensors::ImuParams)
  double gyro_noise_density = sensors::ImuParams{}.gyroscope_noise_density;  ///< rad/s/sqrt(Hz)
  double accel_noise_density =
      sensors::ImuParams{}.accelerometer_noise_density;                       ///< m/s^2/sqrt(Hz)
  double gyro_random_walk = sensors::ImuParams{}.gyroscope_random_walk;       ///< rad/s^2/sqrt(Hz)
  double accel_random_walk = sensors::ImuParams{}.accelerometer_random_walk;  ///< m/s^3/sqrt(Hz)
  double gravity = 9.8;  ///< m/s^2, along world -z
};

}  // namespace clb::estimation
