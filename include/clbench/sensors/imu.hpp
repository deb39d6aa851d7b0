#pragma once
/// \file The simulated IMU: ideal readings from the true motion of the IMU frame, and
/// the noise model.
///
/// Ideal readings are interval averages, as a real IMU's delta-angle and delta-velocity
/// outputs are: the sample at t_k covers (t_k-1, t_k]. Its angular rate is the constant
/// rate that rotates the IMU frame exactly from R_k-1 to R_k (Log(R_k-1^T R_k) / dt);
/// its specific force is the mean world specific force over the interval,
/// (v_k - v_k-1) / dt - g_w, expressed in the IMU frame at the interval's middle
/// rotation R_k-1 Exp(phi / 2). An integrator that rotates by the rate and applies the
/// force at the mid rotation reproduces the true rotation and velocity at every sample
/// exactly (up to rounding); the position to the integration's own order. The first
/// sample of a record has no interval: it reads the instantaneous rate and the last
/// physics step's specific force.
#include <string_view>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/core/time.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/sensors/imu_params.hpp"
#include "clbench/sensors/imu_sample.hpp"

namespace clb::sensors {

/// The ideal reading for the interval from `prev` to `curr` (states of the IMU frame,
/// `prev.t_ns < curr.t_ns`), with gravity `gravity` along world -z. See the file comment.
ImuSample idealImuSample(const dynamics::FrameState& prev, const dynamics::FrameState& curr,
                         double gravity);
/// The instantaneous ideal reading at one state (rate now, specific force of the last step).
ImuSample instantaneousImuSample(const dynamics::FrameState& state, double gravity);

/// The noise model: reading = truth + turn-on bias + drifting bias + white noise, then
/// quantization to the resolution, then saturation (so a reading never leaves the range). Kalibr's
/// discrete convention at the nominal period dt: white sigma = n / sqrt(dt); the drifting bias
/// steps by rw * sqrt(dt) per sample (pure random walk) or follows the exact discretisation of a
/// first-order Gauss-Markov process b' = -b / tau + w, E[w w] = rw^2 (b_k+1 = e^-dt/tau b_k + rw
/// sqrt(tau/2 (1 - e^-2dt/tau)) xi). The drifting bias starts at zero. Streams, each from `streams`
/// under `prefix`:
/// `<prefix>.gyro_white`, `.gyro_bias`, `.accel_white`, `.accel_bias`, `.turn_on`.
class ImuNoiseModel {
 public:
  ImuNoiseModel(const ImuParams& params, const RandomStreams& streams,
                std::string_view prefix = "imu");

  /// Corrupts one ideal reading and advances the drifting biases by one sample.
  ImuSample apply(const ImuSample& ideal);

  /// Total bias (turn-on plus drifting) that the next reading will carry.
  Vec3 gyroBias() const { return gyro_turn_on_ + gyro_drift_; }
  Vec3 accelBias() const { return accel_turn_on_ + accel_drift_; }

 private:
  /// One channel's discrete constants.
  struct Channel {
    double white_sigma = 0.0;  // per sample
    double bias_phi = 1.0;     // bias transition factor
    double bias_sigma = 0.0;   // per-sample bias innovation
    double saturation = 0.0;
    double resolution = 0.0;
  };
  static Channel channelFor(double density, double random_walk, double tau, double saturation,
                            double resolution, double dt);
  static Vec3 corrupt(const Vec3& truth, const Vec3& bias, const Channel& c, Rng& white);
  static void advance(Vec3& drift, const Channel& c, Rng& rng);

  Channel gyro_;
  Channel accel_;
  Rng gyro_white_;
  Rng gyro_bias_;
  Rng accel_white_;
  Rng accel_bias_;
  Vec3 gyro_turn_on_ = Vec3::Zero();
  Vec3 accel_turn_on_ = Vec3::Zero();
  Vec3 gyro_drift_ = Vec3::Zero();
  Vec3 accel_drift_ = Vec3::Zero();
};

/// One sample of the simulated IMU: the measurement, its ideal value and the biases it carries.
struct ImuReading {
  ImuSample measured;
  ImuSample ideal;
  Vec3 gyro_bias = Vec3::Zero();   ///< rad/s, total bias in `measured.gyro`
  Vec3 accel_bias = Vec3::Zero();  ///< m/s^2, total bias in `measured.accel`
};

/// The IMU of an episode: samples at `RateSchedule(update_rate, t0)`, fed the true state
/// of its frame at each sample time by the scheduler.
class Imu {
 public:
  /// `gravity` in m/s^2 along world -z (the robot's).
  Imu(const ImuParams& params, double gravity, const RandomStreams& streams, TimeNs t0_ns = 0,
      std::string_view stream_prefix = "imu");

  const RateSchedule& schedule() const { return schedule_; }
  /// Time of the next sample to take.
  TimeNs nextSampleTime() const { return schedule_.at(next_index_); }
  /// Takes the next sample. Precondition: `imu_state.t_ns == nextSampleTime()` and it is
  /// the true state of the IMU frame at that time.
  ImuReading sample(const dynamics::FrameState& imu_state);

 private:
  double gravity_;
  RateSchedule schedule_;
  ImuNoiseModel noise_;
  std::int64_t next_index_ = 0;
  dynamics::FrameState prev_;
};

}  // namespace clb::sensors
