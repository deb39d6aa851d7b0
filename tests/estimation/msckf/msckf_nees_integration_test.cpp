// Consistency of the msckf filter (label integration: about 3 s of CPU): normalized estimation
// error squared (NEES) over Monte Carlo runs of synthetic feature tracks (known landmarks
// projected along a known motion, pixel noise as the filter assumes) and a noisy IMU.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "clbench/estimation/msckf/msckf_estimator.hpp"
#include "clbench/sensors/imu.hpp"
#include "msckf_synthetic.hpp"

namespace clb::estimation::msckf {
namespace {

constexpr double kG = 9.81;
using Vec15 = Eigen::Matrix<double, 15, 1>;

/// Wilson-Hilferty quantile of chi-square with k dof at the standard normal quantile z.
double chiSquareQuantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3.0);
}
constexpr double kZ975 = 1.959963985;

Vec3 gaussian3(Rng& rng) {
  const double x = rng.gaussian(), y = rng.gaussian(), z = rng.gaussian();
  return Vec3(x, y, z);
}

struct RunNees {
  std::vector<double> nees9;   // orientation, position, velocity
  std::vector<double> nees15;  // and the biases
};

class NoMark final : public ReadyMark {
 public:
  void ready() override {}
};

constexpr int kSeconds = 8;
constexpr int kEvalEveryFrames = 15;  // 0.5 s

RunNees monteCarloRun(std::uint64_t seed, const std::vector<Vec3>& landmarks) {
  const testing::FigureEight path;
  const RandomStreams streams(seed);
  const MsckfParams mp;
  sensors::ImuParams ip;
  ip.gyroscope_turn_on_bias_sigma = mp.initial_sigma_bg;
  ip.accelerometer_turn_on_bias_sigma = mp.initial_sigma_ba;
  sensors::CameraParams camera;
  EstimatorContext context;
  context.imu = &ip;
  context.camera = &camera;
  context.gravity = kG;
  const StereoRig rig = testing::testRig();
  context.T_b_cl = rig.T_i_cl;
  context.T_b_cr = rig.T_i_cr;
  Rng pixels = streams.stream("pixels");
  MsckfEstimator est(
      context, mp,
      [&](const StereoFrame& f, const Mat3&) {
        return testing::observe(landmarks, path.at(f.t_ns).T_w_f, rig, mp.pixel_sigma_px, &pixels);
      },
      false);

  sensors::Imu imu(ip, kG, streams);
  Rng init = streams.stream("init");
  const dynamics::FrameState s0 = path.at(0);
  imu.sample(s0);
  const Vec3 dtheta(mp.initial_sigma_tilt * init.gaussian(),
                    mp.initial_sigma_tilt * init.gaussian(),
                    mp.initial_sigma_yaw * init.gaussian());
  const Vec3 dp = mp.initial_sigma_p * gaussian3(init), dv = mp.initial_sigma_v * gaussian3(init);
  // truth = estimate + error, R_true = Exp(dtheta) R_est
  est.initialize({.t_ns = 0,
                  .T_w_b = makeSE3(expSO3(-dtheta) * s0.R_w_f(), s0.T_w_f.translation() - dp),
                  .v_w = s0.v_w - dv});

  const RateSchedule camera_clock(30.0);
  std::int64_t frame = 1;
  RunNees run;
  Vec3 b_g = Vec3::Zero(), b_a = Vec3::Zero();
  for (int k = 1; k <= 200 * kSeconds; ++k) {
    const dynamics::FrameState s = path.at(imu.nextSampleTime());
    const sensors::ImuReading r = imu.sample(s);
    est.addImu(r.measured);
    b_g = r.gyro_bias;
    b_a = r.accel_bias;
    while (camera_clock.at(frame) <= s.t_ns) {
      const dynamics::FrameState c = path.at(camera_clock.at(frame));
      NoMark mark;
      est.deliver(est.processFrame({.index = frame, .t_ns = c.t_ns}, mark));
      if (frame % kEvalEveryFrames == 0) {
        const ImuState& x = est.filter().state();
        Vec15 e;
        e << logSO3(c.R_w_f() * x.R_w_i.transpose()), c.T_w_f.translation() - x.p_w, c.v_w - x.v_w,
            b_g - x.b_g, b_a - x.b_a;
        const Eigen::Matrix<double, 15, 15> P = est.filter().covariance().topLeftCorner<15, 15>();
        run.nees15.push_back(e.dot(P.ldlt().solve(e)));
        const Eigen::Matrix<double, 9, 9> P9 = P.topLeftCorner<9, 9>();
        run.nees9.push_back(e.head<9>().dot(P9.ldlt().solve(e.head<9>())));
      }
      ++frame;
    }
  }
  EXPECT_EQ(est.status(), EstimatorStatus::kTracking);
  return run;
}

TEST(MsckfNees, AverageNeesLiesInTheChiSquareBounds) {
  constexpr int kRuns = 12;
  const std::vector<Vec3> landmarks = testing::ringLandmarks(250, 11);
  std::vector<RunNees> runs;
  for (int i = 0; i < kRuns; ++i) runs.push_back(monteCarloRun(2000 + i, landmarks));
  const std::size_t times = runs[0].nees9.size();
  ASSERT_EQ(times, static_cast<std::size_t>(kSeconds * 2));

  const double lo9 = chiSquareQuantile(kRuns * 9.0, -kZ975) / kRuns;
  const double hi9 = chiSquareQuantile(kRuns * 9.0, kZ975) / kRuns;
  int outside = 0;
  double grand9 = 0.0, grand15 = 0.0;
  for (std::size_t t = 0; t < times; ++t) {
    double avg9 = 0.0, avg15 = 0.0;
    for (const RunNees& r : runs) {
      avg9 += r.nees9[t] / kRuns;
      avg15 += r.nees15[t] / kRuns;
    }
    grand9 += avg9 / static_cast<double>(times);
    grand15 += avg15 / static_cast<double>(times);
    if (avg9 < lo9 || avg9 > hi9) ++outside;
    std::printf("t %4.1f s: NEES9 %.2f NEES15 %.2f\n", 0.5 * static_cast<double>(t + 1), avg9,
                avg15);
  }
  std::printf(
      "run-averaged NEES9 bounds [%.2f, %.2f]: %d of %zu times outside; mean NEES9 %.3f, "
      "NEES15 %.3f\n",
      lo9, hi9, outside, times, grand9, grand15);
  // a consistent filter leaves each time outside with probability 0.05; more than 4 of 16
  // happens with probability 0.07 % (binomial)
  EXPECT_LE(outside, 4);
  // the grand mean: the unobservable yaw and position errors stay correlated over a run, so
  // the times are not independent; the mean of the per-time averages is held to one time's
  // bounds (its spread is at most that of one time's average)
  EXPECT_GT(grand9, lo9);
  EXPECT_LT(grand9, hi9);
}

}  // namespace
}  // namespace clb::estimation::msckf
