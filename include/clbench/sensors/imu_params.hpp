#pragma once
/// \file IMU noise parameters in Kalibr's `imu.yaml` convention (continuous-time densities).
#include <cmath>
#include <string>

#include "clbench/config/visitor.hpp"

namespace clb::sensors {

/// Noise of a MEMS IMU, with Kalibr's key names, so a Kalibr `imu.yaml` can be used as it
/// is. Discrete white-noise sigma = density / sqrt(dt); bias random-walk step sigma =
/// random_walk * sqrt(dt), dt = 1 / update_rate. The optional terms (turn-on bias,
/// Gauss-Markov correlation time, saturation, resolution) use the rotors_simulator key
/// names where it has them; their defaults switch them off.
struct ImuParams {
  std::string name = "adis16448";                  ///< label used in reports
  std::string rostopic;                            ///< Kalibr's topic name; kept, unused
  double update_rate = 200.0;                      ///< Hz, sample rate
  double accelerometer_noise_density = 2.2563e-3;  ///< m/s^2/sqrt(Hz)
  double accelerometer_random_walk = 8e-5;         ///< m/s^3/sqrt(Hz)
  double gyroscope_noise_density = 4e-4;           ///< rad/s/sqrt(Hz)
  double gyroscope_random_walk = 3e-6;             ///< rad/s^2/sqrt(Hz)

  double gyroscope_turn_on_bias_sigma = 0.0;      ///< rad/s, constant bias per run, per axis
  double accelerometer_turn_on_bias_sigma = 0.0;  ///< m/s^2, constant bias per run, per axis
  /// s; > 0: the drifting bias is first-order Gauss-Markov with this correlation time
  /// (driven by the random walk density); 0: a pure random walk.
  double gyroscope_bias_correlation_time = 0.0;
  double accelerometer_bias_correlation_time = 0.0;  ///< s; as for the gyroscope
  double gyroscope_saturation = 0.0;                 ///< rad/s, |reading| clamp per axis; 0 = none
  double accelerometer_saturation = 0.0;             ///< m/s^2, |reading| clamp per axis; 0 = none
  double gyroscope_resolution = 0.0;                 ///< rad/s, quantization step (LSB); 0 = none
  double accelerometer_resolution = 0.0;             ///< m/s^2, quantization step (LSB); 0 = none

  /// Nominal sample interval, s.
  double periodSeconds() const { return 1.0 / update_rate; }

  void visit(config::Visitor& v) {
    using config::atLeast;
    v.field("name", name, {.doc = "label used in reports"});
    v.field("rostopic", rostopic, {.doc = "Kalibr's topic name; accepted and ignored"});
    v.field("update_rate", update_rate,
            {.unit = "Hz", .doc = "sample rate", .rule = config::inRange(1.0, 10000.0)});
    v.field(
        "accelerometer_noise_density", accelerometer_noise_density,
        {.unit = "m/s^2/sqrt(Hz)", .doc = "accelerometer white noise density", .rule = atLeast(0)});
    v.field(
        "accelerometer_random_walk", accelerometer_random_walk,
        {.unit = "m/s^3/sqrt(Hz)", .doc = "accelerometer bias random walk", .rule = atLeast(0)});
    v.field("gyroscope_noise_density", gyroscope_noise_density,
            {.unit = "rad/s/sqrt(Hz)", .doc = "gyroscope white noise density", .rule = atLeast(0)});
    v.field("gyroscope_random_walk", gyroscope_random_walk,
            {.unit = "rad/s^2/sqrt(Hz)", .doc = "gyroscope bias random walk", .rule = atLeast(0)});
    v.field("gyroscope_turn_on_bias_sigma", gyroscope_turn_on_bias_sigma,
            {.unit = "rad/s",
             .doc = "sigma of the constant per-run gyro bias (0 = off)",
             .rule = atLeast(0)});
    v.field("accelerometer_turn_on_bias_sigma", accelerometer_turn_on_bias_sigma,
            {.unit = "m/s^2",
             .doc = "sigma of the constant per-run accel bias (0 = off)",
             .rule = atLeast(0)});
    v.field("gyroscope_bias_correlation_time", gyroscope_bias_correlation_time,
            {.unit = "s",
             .doc = "Gauss-Markov correlation time of the gyro bias (0 = random walk)",
             .rule = atLeast(0)});
    v.field("accelerometer_bias_correlation_time", accelerometer_bias_correlation_time,
            {.unit = "s",
             .doc = "Gauss-Markov correlation time of the accel bias (0 = random walk)",
             .rule = atLeast(0)});
    v.field("gyroscope_saturation", gyroscope_saturation,
            {.unit = "rad/s", .doc = "gyro range, per axis (0 = unlimited)", .rule = atLeast(0)});
    v.field("accelerometer_saturation", accelerometer_saturation,
            {.unit = "m/s^2",
             .doc = "accelerometer range, per axis (0 = unlimited)",
             .rule = atLeast(0)});
    v.field("gyroscope_resolution", gyroscope_resolution,
            {.unit = "rad/s", .doc = "gyro quantization step (0 = none)", .rule = atLeast(0)});
    v.field(
        "accelerometer_resolution", accelerometer_resolution,
        {.unit = "m/s^2", .doc = "accelerometer quantization step (0 = none)", .rule = atLeast(0)});
    v.require(std::abs(update_rate * 1000.0 - std::round(update_rate * 1000.0)) < 1e-6,
              "update_rate",
              "must have at most 3 decimals (sample times are exact integer nanoseconds)");
  }
};

}  // namespace clb::sensors
