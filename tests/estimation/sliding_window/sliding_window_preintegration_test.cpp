// IMU preintegration of the sliding window: against the known motion, its bias Jacobians
// against re-integration, its covariance against Monte Carlo.
#include <gtest/gtest.h>

#include "clbench/core/random.hpp"
#include "clbench/estimation/sliding_window/preintegration.hpp"
#include "clbench/sensors/imu.hpp"
#include "common/nav_state.hpp"

namespace clb::estimation::sliding_window {
namespace {

constexpr double kGravity = 9.81;

/// A smooth known motion of the IMU frame (position, velocity and orientation analytic).
dynamics::FrameState motion(TimeNs t_ns) {
  const double t = toSeconds(t_ns);
  dynamics::FrameState s;
  s.t_ns = t_ns;
  const Vec3 p(2.0 * std::sin(0.5 * t), std::cos(0.3 * t), 0.1 * t * t);
  const Vec3 v(std::cos(0.5 * t), -0.3 * std::sin(0.3 * t), 0.2 * t);
  const Mat3 R =
      rotationFromRollPitchYaw(0.2 * std::sin(t), -0.1 * std::cos(0.7 * t), 0.5 * t + 0.3);
  s.T_w_f = makeSE3(R, p);
  s.v_w = v;
  return s;
}

constexpr TimeNs kStep = 5'000'000;  // 200 Hz

std::vector<sensors::ImuSample> samples(TimeNs t0, TimeNs t1) {
  std::vector<sensors::ImuSample> out;
  for (TimeNs t = t0 + kStep; t <= t1; t += kStep)
    out.push_back(sensors::idealImuSample(motion(t - kStep), motion(t), kGravity));
  return out;
}

Preintegration integrateAll(const std::vector<sensors::ImuSample>& m, const Vec3& ba,
                            const Vec3& bg, const ImuNoise& noise = {}) {
  Preintegration p(noise, ba, bg);
  for (const auto& s : m) p.integrate(toSeconds(kStep), s.gyro, s.accel);
  return p;
}

NavState stateAt(TimeNs t) { return testing::navStateOf(motion(t)); }

TEST(SlidingWindowPreintegration, MatchesTheKnownMotion) {
  const TimeNs t0 = 1'000'000'000, t1 = 2'500'000'000;  // 1.5 s
  const Preintegration p = integrateAll(samples(t0, t1), Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(p.dt(), 1.5, 1e-12);
  const NavState j = predict(stateAt(t0), p, kGravity);
  const NavState truth = stateAt(t1);
  // rotation and velocity are exact for interval-average readings; position to the
  // integration's order (constant acceleration within a 5 ms step)
  EXPECT_LT(angleBetween(j.q_w_i, truth.q_w_i), 1e-9);
  EXPECT_LT((j.v_w - truth.v_w).norm(), 1e-9);
  EXPECT_LT((j.p_w - truth.p_w).norm(), 1e-4);
  EXPECT_GT((truth.p_w - stateAt(t0).p_w).norm(), 0.5);  // the motion is not trivial

  // propagate() (the fast path) integrates the same way
  NavState s = stateAt(t0);
  for (const auto& m : samples(t0, t1)) propagate(s, kStep, m.gyro, m.accel, kGravity);
  EXPECT_EQ(s.t_ns, t1);
  EXPECT_LT((s.p_w - j.p_w).norm(), 1e-9);
  EXPECT_LT(angleBetween(s.q_w_i, j.q_w_i), 1e-9);
}

TEST(SlidingWindowPreintegration, AppendEqualsOneIntegration) {
  const auto m = samples(0, 1'000'000'000);
  const std::vector<sensors::ImuSample> first(m.begin(), m.begin() + 80),
      second(m.begin() + 80, m.end());
  Preintegration a = integrateAll(first, Vec3(0.01, 0, 0), Vec3(0, 0.001, 0));
  a.append(integrateAll(second, Vec3(0.01, 0, 0), Vec3(0, 0.001, 0)));
  const Preintegration whole = integrateAll(m, Vec3(0.01, 0, 0), Vec3(0, 0.001, 0));
  EXPECT_LT((a.alpha() - whole.alpha()).norm(), 1e-12);
  EXPECT_LT((a.covariance() - whole.covariance()).norm(), 1e-15);
  EXPECT_LT((a.jacobian() - whole.jacobian()).norm(), 1e-9);
}

TEST(SlidingWindowPreintegration, BiasJacobiansMatchReintegration) {
  const auto m = samples(0, 1'000'000'000);
  const Vec3 ba0(0.02, -0.01, 0.03), bg0(0.001, 0.002, -0.001);
  const Preintegration p = integrateAll(m, ba0, bg0);
  const Vec3 dba(0.01, 0.02, -0.015), dbg(0.002, -0.001, 0.0015);
  const Preintegration exact = integrateAll(m, ba0 + dba, bg0 + dbg);
  // first-order correction leaves an error of second order, far below the change itself
  const double change_alpha = (exact.alpha() - p.alpha()).norm();
  const double change_beta = (exact.beta() - p.beta()).norm();
  const double change_gamma = angleBetween(exact.gamma(), p.gamma());
  EXPECT_LT((p.correctedAlpha(ba0 + dba, bg0 + dbg) - exact.alpha()).norm(), 0.02 * change_alpha);
  EXPECT_LT((p.correctedBeta(ba0 + dba, bg0 + dbg) - exact.beta()).norm(), 0.02 * change_beta);
  EXPECT_LT(angleBetween(p.correctedGamma(bg0 + dbg), exact.gamma()), 0.02 * change_gamma);
  // repropagate with the new biases gives the re-integrated terms
  Preintegration r = p;
  r.repropagate(ba0 + dba, bg0 + dbg);
  EXPECT_LT((r.alpha() - exact.alpha()).norm(), 1e-12);
}

TEST(SlidingWindowPreintegration, CovarianceMatchesMonteCarlo) {
  const auto m = samples(0, 200'000'000);  // 0.2 s, 40 readings
  ImuNoise noise;
  noise.gyro_noise_density = 2e-3;
  noise.accel_noise_density = 2e-2;
  noise.gyro_random_walk = 1e-3;
  noise.accel_random_walk = 1e-2;
  const Preintegration nominal = integrateAll(m, Vec3::Zero(), Vec3::Zero(), noise);
  const double dt = toSeconds(kStep);
  Rng rng(7);
  const int runs = 2000;
  Eigen::Matrix<double, 9, 9> C = Eigen::Matrix<double, 9, 9>::Zero();
  for (int r = 0; r < runs; ++r) {
    NavState p;  // from identity without gravity, the state is (alpha, beta, gamma)
    Vec3 ba = Vec3::Zero(), bg = Vec3::Zero();
    for (const auto& s : m) {
      const auto g3 = [&] { return Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()); };
      ba += noise.accel_random_walk * std::sqrt(dt) * g3();
      bg += noise.gyro_random_walk * std::sqrt(dt) * g3();
      propagate(p, kStep, s.gyro + bg + noise.gyro_noise_density / std::sqrt(dt) * g3(),
                s.accel + ba + noise.accel_noise_density / std::sqrt(dt) * g3(), 0.0);
    }
    Eigen::Matrix<double, 9, 1> e;
    e << p.p_w - nominal.alpha(),
        logSO3(nominal.gamma().toRotationMatrix().transpose() * p.q_w_i.toRotationMatrix()),
        p.v_w - nominal.beta();
    C += e * e.transpose() / runs;
  }
  const Eigen::Matrix<double, 9, 9> P = nominal.covariance().topLeftCorner<9, 9>();
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(C(i, i), P(i, i), 0.15 * P(i, i)) << "entry " << i;
  }
  // the correlations of position and velocity errors too
  EXPECT_NEAR(C(0, 6), P(0, 6), 0.15 * std::sqrt(P(0, 0) * P(6, 6)));
}

}  // namespace
}  // namespace clb::estimation::sliding_window
