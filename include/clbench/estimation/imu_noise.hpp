#pragma once
/// \file The IMU model the estimators assume: continuous-time noise densities (Kalibr
/// conventions) and gravity. Every estimator takes it from its context with
/// `imuNoiseOf` (estimator.hpp), so all use the experiment's IMU part the same way.

namespace clb::estimation {

struct ImuNoise {
  double gyro_noise_density = 4e-4;        ///< rad/s/sqrt(Hz)
  double accel_noise_density = 2.2563e-3;  ///< m/s^2/sqrt(Hz)
  double gyro_random_walk = 3e-6;          ///< rad/s^2/sqrt(Hz)
  double accel_random_walk = 8e-5;         ///< m/s^3/sqrt(Hz)
  double gravity = 9.8;                    ///< m/s^2, along world -z
};

}  // namespace clb::estimation
