#include "clbench/control/near_identity.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "clbench/core/error.hpp"

namespace clb::control {
namespace {

// (x, y, theta, v, w, lambda); theta is not wrapped during integration
using State = std::array<double, 6>;

struct Carrot {
  Vec2 position;
  Vec2 velocity;
};

// arc length s(t) and speed s'(t) of the carrot: constant `speed` from t = 0 to the end
// when `accel` is 0, else a trapezoidal (or, on a short path, triangular) profile with
// acceleration and deceleration `accel`
class CarrotProfile {
 public:
  CarrotProfile(double length, double speed, double accel) : length_(length), accel_(accel) {
    if (accel <= 0.0) {
      peak_ = speed;
      ramp_ = 0.0;
      cruise_ = length / speed;
    } else {
      peak_ = std::min(speed, std::sqrt(accel * length));
      ramp_ = peak_ / accel;
      cruise_ = (length - peak_ * ramp_) / peak_;
    }
  }
  double travelTime() const { return 2.0 * ramp_ + cruise_; }
  // (s, s') at t seconds after the start
  std::pair<double, double> at(double t) const {
    if (t <= 0.0) return {0.0, 0.0};
    if (t >= travelTime()) return {length_, 0.0};
    if (t < ramp_) return {0.5 * accel_ * t * t, accel_ * t};
    if (t <= ramp_ + cruise_) return {0.5 * peak_ * ramp_ + peak_ * (t - ramp_), peak_};
    const double left = travelTime() - t;
    return {length_ - 0.5 * accel_ * left * left, accel_ * left};
  }

 private:
  double length_;
  double accel_;
  double peak_;    // m/s, cruise speed
  double ramp_;    // s, duration of the acceleration (and of the deceleration)
  double cruise_;  // s, duration at the cruise speed
};

class Generator {
 public:
  Generator(const HermitePath& path, double speed, const NearIdentityParams& p)
      : path_(path), p_(p), profile_(path.length(), speed, p.carrot_acceleration) {}

  // carrot at time t (s) after the start
  Carrot carrot(double t) const {
    const auto [s, speed] = profile_.at(t);
    return {path_.point(s), speed * path_.unitTangent(s)};
  }

  State derivative(double t, const State& x) const {
    const double theta = x[2], v = x[3], w = x[4], lambda = x[5];
    const double c = std::cos(theta), s = std::sin(theta);
    const double lambda_dot = -p_.c_lambda * (lambda - p_.epsilon);
    const Carrot goal = carrot(t);
    // R^T of world vectors, then diag(1, 1/lambda): R_lambda^-1
    const auto toBodyLambda = [&](const Vec2& a) {
      return Vec2(c * a.x() + s * a.y(), (-s * a.x() + c * a.y()) / lambda);
    };
    const Vec2 p_virtual(x[0] + lambda * c, x[1] + lambda * s);
    const Vec2 e_pos = toBodyLambda(goal.position - p_virtual);
    const Vec2 e_vel = toBodyLambda(goal.velocity);
    // W V and (W - c_lambda I) lambda' e1
    const Vec2 w_v(-lambda * w * w, (w / lambda) * v + (lambda_dot / lambda) * w);
    const Vec2 w_e1(-p_.c_lambda * lambda_dot, (w / lambda) * lambda_dot);
    double u1 =
        p_.c_p * e_pos.x() + p_.c_d * (e_vel.x() - v) - p_.c_d * lambda_dot - w_v.x() - w_e1.x();
    double u2 = p_.c_p * e_pos.y() + p_.c_d * (e_vel.y() - w) - w_v.y() - w_e1.y();
    u1 = limitRate(std::clamp(u1, -p_.a_max, p_.a_max), v, p_.v_max);
    u2 = limitRate(std::clamp(u2, -p_.w_dot_max, p_.w_dot_max), w, p_.w_max);
    return {v * c, v * s, w, u1, u2, lambda_dot};
  }

  Vec2 virtualPoint(const State& x) const {
    return Vec2(x[0] + x[5] * std::cos(x[2]), x[1] + x[5] * std::sin(x[2]));
  }

  double travelTime() const { return profile_.travelTime(); }

 private:
  // no acceleration that would push |value| past `limit`
  static double limitRate(double rate, double value, double limit) {
    if ((value >= limit && rate > 0.0) || (value <= -limit && rate < 0.0)) return 0.0;
    return rate;
  }

  const HermitePath& path_;
  const NearIdentityParams& p_;
  CarrotProfile profile_;
};

State add(const State& a, const State& b, double h) {
  State r;
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = a[i] + h * b[i];
  return r;
}

}  // namespace

ReferenceTrajectory generateReference(const HermitePath& path, double speed, const Pose2& start,
                                      const NearIdentityParams& params, TimeNs t0_ns) {
  if (!(speed > 0.0)) {
    throw InvalidArgument("desired speed must be > 0, got " + std::to_string(speed));
  }
  if (!(params.lambda0 > params.epsilon)) {
    throw InvalidArgument("near-identity lambda0 must be greater than epsilon");
  }
  if (params.substeps < 1) throw InvalidArgument("near-identity substeps must be >= 1");
  const Generator gen(path, speed, params);
  const RateSchedule schedule(params.output_rate_hz, t0_ns);
  const auto limit_ns =
      fromSeconds(gen.travelTime() + params.settle_time_limit);  // after t0, the latest end

  State x{start.x, start.y, start.theta, 0.0, 0.0, params.lambda0};
  std::vector<ReferenceState> samples;
  samples.push_back({t0_ns, start, 0.0, 0.0});
  ReferenceSummary summary;
  summary.carrot_end_ns = t0_ns + fromSeconds(gen.travelTime());
  for (std::int64_t k = 1;; ++k) {
    // RK4 from output sample k-1 to k in equal substeps
    const double t_begin = toSeconds(schedule.at(k - 1) - t0_ns);
    const double t_end = toSeconds(schedule.at(k) - t0_ns);
    const double h = (t_end - t_begin) / params.substeps;
    for (int i = 0; i < params.substeps; ++i) {
      const double t = t_begin + h * i;
      const State k1 = gen.derivative(t, x);
      const State k2 = gen.derivative(t + 0.5 * h, add(x, k1, 0.5 * h));
      const State k3 = gen.derivative(t + 0.5 * h, add(x, k2, 0.5 * h));
      const State k4 = gen.derivative(t + h, add(x, k3, h));
      for (std::size_t j = 0; j < x.size(); ++j) {
        x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      }
      x[3] = std::clamp(x[3], -params.v_max, params.v_max);
      x[4] = std::clamp(x[4], -params.w_max, params.w_max);
    }
    const TimeNs t_ns = schedule.at(k);
    samples.push_back({t_ns, Pose2{x[0], x[1], wrapAngle(x[2])}, x[3], x[4]});
    const double distance = (gen.carrot(t_end).position - gen.virtualPoint(x)).norm();
    summary.max_carrot_distance = std::max(summary.max_carrot_distance, distance);
    if (t_end >= gen.travelTime()) {
      if (distance <= params.settle_position_tolerance &&
          std::abs(x[3]) <= params.settle_speed_tolerance &&
          std::abs(x[4]) <= params.settle_speed_tolerance) {
        summary.converged = true;
        break;
      }
    }
    if (t_ns - t0_ns >= limit_ns) break;
  }
  return ReferenceTrajectory(std::move(samples), params.output_rate_hz, summary);
}

}  // namespace clb::control
