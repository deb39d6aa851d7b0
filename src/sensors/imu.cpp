#include "clbench/sensors/imu.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::sensors {
namespace {
Vec3 gaussian3(Rng& rng) {
  const double x = rng.gaussian();
  const double y = rng.gaussian();
  const double z = rng.gaussian();
  return Vec3(x, y, z);
}
}  // namespace

ImuSample idealImuSample(const dynamics::FrameState& prev, const dynamics::FrameState& curr,
                         double gravity) {
  CLB_CHECK(curr.t_ns > prev.t_ns, "IMU interval must be positive: ", prev.t_ns, " -> ", curr.t_ns);
  const double dt = toSeconds(curr.t_ns - prev.t_ns);
  const Mat3 R_prev = prev.R_w_f();
  const Vec3 phi = logSO3(R_prev.transpose() * curr.R_w_f());
  const Mat3 R_mid = R_prev * expSO3(0.5 * phi);
  const Vec3 mean_specific_force_w = (curr.v_w - prev.v_w) / dt + Vec3(0.0, 0.0, gravity);
  return {.t_ns = curr.t_ns, .gyro = phi / dt, .accel = R_mid.transpose() * mean_specific_force_w};
}

ImuSample instantaneousImuSample(const dynamics::FrameState& state, double gravity) {
  return {.t_ns = state.t_ns, .gyro = state.omega_f(), .accel = state.specificForce(gravity)};
}

ImuNoiseModel::Channel ImuNoiseModel::channelFor(double density, double random_walk, double tau,
                                                 double saturation, double resolution, double dt) {
  Channel c;
  c.white_sigma = density / std::sqrt(dt);
  if (tau > 0.0) {
    c.bias_phi = std::exp(-dt / tau);
    c.bias_sigma = random_walk * std::sqrt(0.5 * tau * (1.0 - c.bias_phi * c.bias_phi));
  } else {
    c.bias_phi = 1.0;
    c.bias_sigma = random_walk * std::sqrt(dt);
  }
  c.saturation = saturation;
  c.resolution = resolution;
  return c;
}

ImuNoiseModel::ImuNoiseModel(const ImuParams& params, const RandomStreams& streams,
                             std::string_view prefix)
    : gyro_(channelFor(params.gyroscope_noise_density, params.gyroscope_random_walk,
                       params.gyroscope_bias_correlation_time, params.gyroscope_saturation,
                       params.gyroscope_resolution, params.periodSeconds())),
      accel_(channelFor(params.accelerometer_noise_density, params.accelerometer_random_walk,
                        params.accelerometer_bias_correlation_time, params.accelerometer_saturation,
                        params.accelerometer_resolution, params.periodSeconds())),
      gyro_white_(streams.stream(std::string(prefix) + ".gyro_white")),
      gyro_bias_(streams.stream(std::string(prefix) + ".gyro_bias")),
      accel_white_(streams.stream(std::string(prefix) + ".accel_white")),
      accel_bias_(streams.stream(std::string(prefix) + ".accel_bias")) {
  Rng turn_on = streams.stream(std::string(prefix) + ".turn_on");
  gyro_turn_on_ = params.gyroscope_turn_on_bias_sigma * gaussian3(turn_on);
  accel_turn_on_ = params.accelerometer_turn_on_bias_sigma * gaussian3(turn_on);
}

Vec3 ImuNoiseModel::corrupt(const Vec3& truth, const Vec3& bias, const Channel& c, Rng& white) {
  Vec3 y = truth + bias + c.white_sigma * gaussian3(white);
  for (int i = 0; i < 3; ++i) {
    if (c.resolution > 0.0) y[i] = c.resolution * std::round(y[i] / c.resolution);
    if (c.saturation > 0.0) y[i] = std::clamp(y[i], -c.saturation, c.saturation);
  }
  return y;
}

void ImuNoiseModel::advance(Vec3& drift, const Channel& c, Rng& rng) {
  drift = c.bias_phi * drift + c.bias_sigma * gaussian3(rng);
}

ImuSample ImuNoiseModel::apply(const ImuSample& ideal) {
  ImuSample out;
  out.t_ns = ideal.t_ns;
  out.gyro = corrupt(ideal.gyro, gyroBias(), gyro_, gyro_white_);
  out.accel = corrupt(ideal.accel, accelBias(), accel_, accel_white_);
  advance(gyro_drift_, gyro_, gyro_bias_);
  advance(accel_drift_, accel_, accel_bias_);
  return out;
}

Imu::Imu(const ImuParams& params, double gravity, const RandomStreams& streams, TimeNs t0_ns,
         std::string_view stream_prefix)
    : gravity_(gravity),
      schedule_(params.update_rate, t0_ns),
      noise_(params, streams, stream_prefix) {}

ImuReading Imu::sample(const dynamics::FrameState& imu_state) {
  CLB_CHECK(imu_state.t_ns == nextSampleTime(), "IMU sample at ", imu_state.t_ns, " ns, expected ",
            nextSampleTime());
  ImuReading r;
  r.ideal = next_index_ == 0 ? instantaneousImuSample(imu_state, gravity_)
                             : idealImuSample(prev_, imu_state, gravity_);
  r.gyro_bias = noise_.gyroBias();
  r.accel_bias = noise_.accelBias();
  r.measured = noise_.apply(r.ideal);
  prev_ = imu_state;
  ++next_index_;
  return r;
}

}  // namespace clb::sensors
