#pragma once
// Test fixtures of the sensors tests.
#include "clbench/sensors/imu_params.hpp"

namespace clb::testing {

/// An IMU at `rate_hz` with every noise term off: its readings are the ideal ones.
inline sensors::ImuParams noiseFreeImu(double rate_hz = 200.0) {
  sensors::ImuParams p;
  p.update_rate = rate_hz;
  p.accelerometer_noise_density = 0.0;
  p.accelerometer_random_walk = 0.0;
  p.gyroscope_noise_density = 0.0;
  p.gyroscope_random_walk = 0.0;
  return p;
}

}  // namespace clb::testing
