#include "clbench/estimation/sliding_window/preintegration.hpp"

#include "clbench/core/error.hpp"

namespace clb::estimation::sliding_window {

Preintegration::Preintegration(const ImuNoise& noise, const Vec3& b_a, const Vec3& b_g)
    : noise_(noise), b_a_(b_a), b_g_(b_g) {}

void Preintegration::integrate(double dt_s, const Vec3& gyro, const Vec3& accel) {
  CLB_CHECK(dt_s > 0.0, "preintegration step must be positive: ", dt_s);
  readings_.push_back({dt_s, gyro, accel});
  step(readings_.back());
}

void Preintegration::append(const Preintegration& other) {
  for (const Reading& m : other.readings_) {
    readings_.push_back(m);
    step(m);
  }
}

void Preintegration::repropagate(const Vec3& b_a, const Vec3& b_g) {
  b_a_ = b_a;
  b_g_ = b_g;
  dt_ = 0.0;
  alpha_.setZero();
  beta_.setZero();
  gamma_.setIdentity();
  P_.setZero();
  J_.setIdentity();
  for (const Reading& m : readings_) step(m);
}

void Preintegration::step(const Reading& m) {
  const double dt = m.dt_s;
  const Vec3 w = m.gyro - b_g_;
  const Vec3 a = m.accel - b_a_;
  const Vec3 phi = w * dt;
  const Mat3 dR = expSO3(phi);
  const Mat3 H = expSO3(0.5 * phi);  // to the interval's middle rotation
  const Mat3 R = gamma_.toRotationMatrix();
  const Mat3 Rm = R * H;
  const Mat3 Jr = rightJacobianSO3(phi);
  const Mat3 Jr_half = rightJacobianSO3(0.5 * phi);
  const Mat3 Rm_a = Rm * hat(a);
  const Vec3 acc = Rm * a;

  // error-state transition F and noise input G (columns n_a, n_g, n_ba, n_bg)
  Mat15 F = Mat15::Identity();
  Eigen::Matrix<double, 15, 12> G = Eigen::Matrix<double, 15, 12>::Zero();
  const Mat3 I = Mat3::Identity();
  const Mat3 beta_theta = -dt * Rm_a * H.transpose();
  const Mat3 beta_bg = 0.5 * dt * dt * Rm_a * Jr_half;
  F.block<3, 3>(kAlpha, kTheta) = 0.5 * dt * beta_theta;
  F.block<3, 3>(kAlpha, kBeta) = dt * I;
  F.block<3, 3>(kAlpha, kBa) = -0.5 * dt * dt * Rm;
  F.block<3, 3>(kAlpha, kBg) = 0.5 * dt * beta_bg;
  F.block<3, 3>(kTheta, kTheta) = dR.transpose();
  F.block<3, 3>(kTheta, kBg) = -dt * Jr;
  F.block<3, 3>(kBeta, kTheta) = beta_theta;
  F.block<3, 3>(kBeta, kBa) = -dt * Rm;
  F.block<3, 3>(kBeta, kBg) = beta_bg;
  G.block<3, 3>(kAlpha, 0) = -0.5 * dt * dt * Rm;
  G.block<3, 3>(kAlpha, 3) = 0.5 * dt * beta_bg;
  G.block<3, 3>(kTheta, 3) = -dt * Jr;
  G.block<3, 3>(kBeta, 0) = -dt * Rm;
  G.block<3, 3>(kBeta, 3) = beta_bg;
  G.block<3, 3>(kBa, 6) = I;
  G.block<3, 3>(kBg, 9) = I;
  Eigen::Matrix<double, 12, 1> q;
  const double sa = noise_.accel_noise_density * noise_.accel_noise_density / dt;
  const double sg = noise_.gyro_noise_density * noise_.gyro_noise_density / dt;
  const double sba = noise_.accel_random_walk * noise_.accel_random_walk * dt;
  const double sbg = noise_.gyro_random_walk * noise_.gyro_random_walk * dt;
  q << sa, sa, sa, sg, sg, sg, sba, sba, sba, sbg, sbg, sbg;

  P_ = F * P_ * F.transpose() + G * q.asDiagonal() * G.transpose();
  J_ = F * J_;

  alpha_ += beta_ * dt + 0.5 * acc * dt * dt;
  beta_ += acc * dt;
  gamma_ = (gamma_ * Quat(dR)).normalized();
  dt_ += dt;
}

Vec3 Preintegration::correctedAlpha(const Vec3& b_a, const Vec3& b_g) const {
  return alpha_ + J_.block<3, 3>(kAlpha, kBa) * (b_a - b_a_) +
         J_.block<3, 3>(kAlpha, kBg) * (b_g - b_g_);
}

Vec3 Preintegration::correctedBeta(const Vec3& b_a, const Vec3& b_g) const {
  return beta_ + J_.block<3, 3>(kBeta, kBa) * (b_a - b_a_) +
         J_.block<3, 3>(kBeta, kBg) * (b_g - b_g_);
}

Quat Preintegration::correctedGamma(const Vec3& b_g) const {
  return (gamma_ * Quat(expSO3(J_.block<3, 3>(kTheta, kBg) * (b_g - b_g_)))).normalized();
}

}  // namespace clb::estimation::sliding_window

namespace clb::estimation::sliding_window {

void propagate(NavState& s, TimeNs dt_ns, const Vec3& gyro, const Vec3& accel, double gravity) {
  const double dt = toSeconds(dt_ns);
  const Vec3 phi = (gyro - s.b_g) * dt;
  const Quat q_mid = s.q_w_i * Quat(expSO3(0.5 * phi));
  const Vec3 acc = q_mid * (accel - s.b_a) + Vec3(0.0, 0.0, -gravity);
  s.p_w += s.v_w * dt + 0.5 * acc * dt * dt;
  s.v_w += acc * dt;
  s.q_w_i = (s.q_w_i * Quat(expSO3(phi))).normalized();
  s.t_ns += dt_ns;
}

NavState predict(const NavState& s, const Preintegration& p, double gravity) {
  const double dt = p.dt();
  const Vec3 g(0.0, 0.0, -gravity);
  NavState out = s;
  out.t_ns = s.t_ns + fromSeconds(dt);
  out.p_w = s.p_w + s.v_w * dt + 0.5 * g * dt * dt + s.q_w_i * p.correctedAlpha(s.b_a, s.b_g);
  out.v_w = s.v_w + g * dt + s.q_w_i * p.correctedBeta(s.b_a, s.b_g);
  out.q_w_i = (s.q_w_i * p.correctedGamma(s.b_g)).normalized();
  return out;
}

}  // namespace clb::estimation::sliding_window
