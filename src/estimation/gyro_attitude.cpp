#include "clbench/estimation/gyro_attitude.hpp"

#include <algorithm>
#include <cmath>

#include "clbench/core/error.hpp"

namespace clb::estimation {

void GyroAttitude::initialize(TimeNs t_ns, const Mat3& R_w_imu, const Vec3& b_g) {
  history_.assign(1, State{t_ns, R_w_imu, Vec3::Zero()});
  t0_ns_ = t_ns;
  b_g_ = b_g;
}

void GyroAttitude::addGyro(TimeNs t_ns, const Vec3& gyro) {
  CLB_CHECK(initialized(), "gyro attitude used before initialize()");
  const State& last = history_.back();
  if (t_ns <= last.t_ns) return;
  const Vec3 rate = gyro - b_g_;
  Mat3 R = last.R_w_imu * expSO3(rate * toSeconds(t_ns - last.t_ns));
  // re-orthonormalize: thousands of products drift off SO(3) by rounding
  R = Quat(R).normalized().toRotationMatrix();
  history_.push_back(State{t_ns, R, rate});
  while (history_.size() > 2 && toSeconds(t_ns - history_[1].t_ns) > kHistoryS)
    history_.pop_front();
}

Mat3 GyroAttitude::at(TimeNs t_ns) const {
  CLB_CHECK(initialized(), "gyro attitude used before initialize()");
  // the newest state at or before t_ns, turned on with the rate of the interval after it
  const auto after = std::upper_bound(history_.begin(), history_.end(), t_ns,
                                      [](TimeNs t, const State& s) { return t < s.t_ns; });
  if (after == history_.begin()) return history_.front().R_w_imu;
  const State& s = *std::prev(after);
  const Vec3& rate = after != history_.end() ? after->rate : s.rate;
  return s.R_w_imu * expSO3(rate * toSeconds(t_ns - s.t_ns));
}

double GyroAttitude::sigmaRad(TimeNs t_ns, const ImuNoise& noise) const {
  const double t = std::max(0.0, toSeconds(t_ns - t0_ns_));
  const double n = noise.gyro_noise_density, w = noise.gyro_random_walk;
  return std::sqrt(n * n * t + w * w * t * t * t / 3.0);
}

}  // namespace clb::estimation
