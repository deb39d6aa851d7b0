// Consistency of the fusion filter: normalized estimation error squared (NEES) over Monte
// Carlo runs on synthetic data generated with the noise the filter assumes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "clbench/core/random.hpp"
#include "clbench/estimation/fusion_filter.hpp"
#include "clbench/sensors/imu.hpp"
#include "common/motion_fixtures.hpp"

namespace clb::estimation {
namespace {

constexpr double kG = 9.81;
using Vec15 = Eigen::Matrix<double, 15, 1>;

using clb::testing::FigureEight;

Vec3 gaussian3(Rng& rng) {
  const double x = rng.gaussian(), y = rng.gaussian(), z = rng.gaussian();
  return Vec3(x, y, z);
}

/// The filter's error state at one time: truth minus estimate, orientation on the manifold
/// with the filter's right perturbation (q_true = q_est Exp(dtheta)).
Vec15 errorState(const FusionState& est, const dynamics::FrameState& truth, const Vec3& b_g,
                 const Vec3& b_a) {
  Vec15 e;
  e << truth.T_w_f.translation() - est.p_w, truth.v_w - est.v_w,
      logSO3(est.q_w_b.toRotationMatrix().transpose() * truth.R_w_f()), b_g - est.b_g,
      b_a - est.b_a;
  return e;
}

/// Quantile of the chi-square distribution with k degrees of freedom at the standard
/// normal quantile z (Wilson-Hilferty; relative error below 1e-3 for k >= 100).
double chiSquareQuantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3.0);
}
constexpr double kZ975 = 1.959963985;

struct RunNees {
  std::vector<double> nees15;  // at each evaluation time
  std::vector<double> nees9;   // position, velocity, orientation only (marginal covariance)
};

constexpr int kImuRateHz = 200;
constexpr int kSeconds = 20;
constexpr int kEvalEveryImu = 100;  // every 0.5 s

/// One run: IMU with white noise and bias random walk at the filter's densities and turn-on
/// biases drawn from the filter's initial bias sigmas; poses at 30 Hz with the filter's
/// measurement noise; the initial state drawn from the filter's initial covariance.
RunNees monteCarloRun(std::uint64_t seed, const FusionParams& fp) {
  const FigureEight path;
  const RandomStreams streams(seed);
  sensors::ImuParams ip;
  ip.update_rate = kImuRateHz;
  ip.gyroscope_noise_density = fp.imu.gyro_noise_density;
  ip.accelerometer_noise_density = fp.imu.accel_noise_density;
  ip.gyroscope_random_walk = fp.imu.gyro_random_walk;
  ip.accelerometer_random_walk = fp.imu.accel_random_walk;
  ip.gyroscope_turn_on_bias_sigma = fp.initial_sigma_bg;
  ip.accelerometer_turn_on_bias_sigma = fp.initial_sigma_ba;
  sensors::Imu imu(ip, kG, streams);
  Rng init = streams.stream("init");
  Rng pose_noise = streams.stream("pose");

  const dynamics::FrameState s0 = path.at(0);
  imu.sample(s0);  // sample 0 has no interval; the filter starts from it
  const Vec3 dp = fp.initial_sigma_p * gaussian3(init);
  const Vec3 dv = fp.initial_sigma_v * gaussian3(init);
  const Vec3 dtheta = fp.initial_sigma_q * gaussian3(init);
  FusionFilter filter(fp);
  filter.initialize(0, makeSE3(s0.R_w_f() * expSO3(-dtheta), s0.T_w_f.translation() - dp),
                    s0.v_w - dv);

  const RateSchedule camera(30.0);
  std::int64_t next_frame = 1;
  RunNees run;
  for (int k = 1; k <= kImuRateHz * kSeconds; ++k) {
    const dynamics::FrameState s = path.at(imu.nextSampleTime());
    const sensors::ImuReading r = imu.sample(s);
    filter.addImu(s.t_ns, r.measured.gyro, r.measured.accel);
    if (k % kEvalEveryImu == 0) {
      const Vec15 e = errorState(filter.state(), s, r.gyro_bias, r.accel_bias);
      const Mat15& P = filter.state().P;
      run.nees15.push_back(e.dot(P.ldlt().solve(e)));
      const Eigen::Matrix<double, 9, 9> P9 = P.topLeftCorner<9, 9>();
      run.nees9.push_back(e.head<9>().dot(P9.ldlt().solve(e.head<9>())));
    }
    // poses captured up to now, applied at their capture stamps
    while (camera.at(next_frame) <= s.t_ns) {
      const dynamics::FrameState c = path.at(camera.at(next_frame++));
      const SE3 z = makeSE3(c.R_w_f() * expSO3(fp.pose_sigma_q * gaussian3(pose_noise)),
                            c.T_w_f.translation() + fp.pose_sigma_p * gaussian3(pose_noise));
      EXPECT_EQ(filter.addPose(c.t_ns, z), MeasurementOutcome::kApplied);
    }
  }
  return run;
}

FusionParams filterParams() {
  FusionParams p;
  p.imu.gravity = kG;
  return p;
}

TEST(FusionFilterNees, AverageNeesLiesInTheChiSquareBounds) {
  constexpr int kRuns = 24;
  const FusionParams fp = filterParams();
  std::vector<RunNees> runs;
  for (int i = 0; i < kRuns; ++i) runs.push_back(monteCarloRun(1000 + i, fp));
  const std::size_t times = runs[0].nees15.size();

  // at each evaluation time the run average: kRuns * avg ~ chi2(kRuns * dim)
  const double lo15 = chiSquareQuantile(kRuns * 15.0, -kZ975) / kRuns;
  const double hi15 = chiSquareQuantile(kRuns * 15.0, kZ975) / kRuns;
  int outside = 0;
  double grand15 = 0.0, grand9 = 0.0;
  for (std::size_t t = 0; t < times; ++t) {
    double avg = 0.0, avg9 = 0.0;
    for (const RunNees& r : runs) {
      avg += r.nees15[t] / kRuns;
      avg9 += r.nees9[t] / kRuns;
    }
    grand15 += avg / static_cast<double>(times);
    grand9 += avg9 / static_cast<double>(times);
    if (avg < lo15 || avg > hi15) ++outside;
  }
  std::printf(
      "run-averaged NEES15 bounds [%.2f, %.2f]: %d of %zu times outside; "
      "mean NEES15 %.3f, NEES9 %.3f\n",
      lo15, hi15, outside, times, grand15, grand9);
  // a consistent filter leaves each time outside with probability 0.05; more than 7 of the
  // 40 outside happens with probability 0.07 % (binomial)
  ASSERT_EQ(times, 40u);
  EXPECT_LE(outside, 7);

  // position, velocity and orientation errors decorrelate within a few pose updates (0.1 s),
  // so the samples 0.5 s apart are treated as independent: N K avg ~ chi2(N K 9)
  const double n9 = static_cast<double>(kRuns * times) * 9.0;
  const double samples = static_cast<double>(kRuns * times);
  EXPECT_GT(grand9, chiSquareQuantile(n9, -kZ975) / samples);
  EXPECT_LT(grand9, chiSquareQuantile(n9, kZ975) / samples);
}

// Ideal IMU readings (interval means, sensors::idealImuSample) and exact poses: what is left
// is the integration's own error. Position: the trapezoid rule of p += v dt + a dt^2 / 2
// (~1e-7 m here). Orientation: a pose stamped inside an IMU interval is applied on the state
// propagated to the stamp with that interval's mean rate, which is exact only at the
// interval's ends (~1e-6 rad on this path; ~1e-7 rad with stamps on IMU samples).
TEST(FusionFilterNees, NoiseFreeInputsKeepTheErrorBelowAMicrometre) {
  const FigureEight path;
  FusionFilter filter(filterParams());
  dynamics::FrameState prev = path.at(0);
  filter.initialize(0, prev.T_w_f, prev.v_w);
  const RateSchedule imu(kImuRateHz), camera(30.0);
  std::int64_t next_frame = 1;
  double max_p = 0.0, max_theta = 0.0;
  for (int k = 1; k <= kImuRateHz * kSeconds; ++k) {
    const dynamics::FrameState s = path.at(imu.at(k));
    const sensors::ImuSample r = sensors::idealImuSample(prev, s, kG);
    filter.addImu(s.t_ns, r.gyro, r.accel);
    prev = s;
    while (camera.at(next_frame) <= s.t_ns) {
      const dynamics::FrameState c = path.at(camera.at(next_frame++));
      filter.addPose(c.t_ns, c.T_w_f);
    }
    const Vec15 e = errorState(filter.state(), s, Vec3::Zero(), Vec3::Zero());
    max_p = std::max(max_p, e.head<3>().norm());
    max_theta = std::max(max_theta, e.segment<3>(6).norm());
  }
  std::printf("noise-free: max position error %.3g m, orientation %.3g rad\n", max_p, max_theta);
  EXPECT_LT(max_p, 1e-6);
  EXPECT_LT(max_theta, 1e-5);
}

}  // namespace
}  // namespace clb::estimation
