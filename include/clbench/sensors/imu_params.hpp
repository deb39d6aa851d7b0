#pragma once
/// \file IMU noise parameters in Kalibr's `imu.yaml` convention (continuous-time densities).
#include <string>

#include "clbench/config/visitor.hpp"

namespace clb::sensors {

/// Noise densities of a MEMS IMU, with Kalibr's key names, so a Kalibr `imu.yaml` can be
/// used as it is. Discrete white-noise sigma = density / sqrt(dt); bias random-walk step
/// sigma = random_walk * sqrt(dt).
struct ImuParams {
  std::string name = "adis16448";  ///< label used in reports
  std::string rostopic;            ///< Kalibr's topic name; kept, unused
  double update_rate = 200.0;      ///< Hz, sample rate
  double accelerometer_noise_density = 2.2563e-3;  ///< m/s^2/sqrt(Hz)
  double accelerometer_random_walk = 8e-5;         ///< m/s^3/sqrt(Hz)
  double gyroscope_noise_density = 4e-4;           ///< rad/s/sqrt(Hz)
  double gyroscope_random_walk = 3e-6;             ///< rad/s^2/sqrt(Hz)

  void visit(config::Visitor& v) {
    using config::atLeast;
    v.field("name", name, {.doc = "label used in reports"});
    v.field("rostopic", rostopic, {.doc = "Kalibr's topic name; accepted and ignored"});
    v.field("update_rate", update_rate,
            {.unit = "Hz", .doc = "sample rate", .rule = config::inRange(1.0, 10000.0)});
    v.field("accelerometer_noise_density", accelerometer_noise_density,
            {.unit = "m/s^2/sqrt(Hz)", .doc = "accelerometer white noise density", .rule = atLeast(0)});
    v.field("accelerometer_random_walk", accelerometer_random_walk,
            {.unit = "m/s^3/sqrt(Hz)", .doc = "accelerometer bias random walk", .rule = atLeast(0)});
    v.field("gyroscope_noise_density", gyroscope_noise_density,
            {.unit = "rad/s/sqrt(Hz)", .doc = "gyroscope white noise density", .rule = atLeast(0)});
    v.field("gyroscope_random_walk", gyroscope_random_walk,
            {.unit = "rad/s^2/sqrt(Hz)", .doc = "gyroscope bias random walk", .rule = atLeast(0)});
  }
};

}  // namespace clb::sensors
