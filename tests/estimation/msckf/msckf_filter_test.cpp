// The msckf filter's propagation against analytic motion and noise growth, and the
// estimator's fast/slow path split.
#include <gtest/gtest.h>

#include <cmath>

#include "clbench/estimation/msckf/filter.hpp"
#include "clbench/estimation/msckf/msckf_estimator.hpp"
#include "clbench/sensors/imu.hpp"
#include "msckf_synthetic.hpp"

namespace clb::estimation::msckf {
namespace {

constexpr double kG = 9.81;

/// A circle at constant speed and yaw rate: p = r (sin wt, 1 - cos wt, 0), yaw = wt.
dynamics::FrameState circleAt(TimeNs t_ns, double v, double w) {
  const double t = toSeconds(t_ns), r = v / w;
  dynamics::FrameState s;
  s.t_ns = t_ns;
  s.T_w_f =
      makeSE3(rotationFromYaw(w * t), Vec3(r * std::sin(w * t), r * (1.0 - std::cos(w * t)), 0.0));
  s.v_w = Vec3(v * std::cos(w * t), v * std::sin(w * t), 0.0);
  return s;
}

MsckfFilter makeFilter(const ImuNoise& noise = {}) {
  ImuNoise n = noise;
  n.gravity = kG;
  return MsckfFilter(MsckfParams{}, n, testing::testRig(), testing::kFocal);
}

ImuState stateFrom(const dynamics::FrameState& s) {
  ImuState x;
  x.t_ns = s.t_ns;
  x.R_w_i = s.R_w_f();
  x.p_w = s.T_w_f.translation();
  x.v_w = s.v_w;
  return x;
}

TEST(MsckfFilter, PropagationFollowsAConstantRateCircle) {
  constexpr double kV = 1.0, kW = 0.5;
  MsckfFilter filter = makeFilter();
  dynamics::FrameState prev = circleAt(0, kV, kW);
  filter.initialize(stateFrom(prev));
  const RateSchedule imu(200.0);
  for (int k = 1; k <= 200 * 8; ++k) {  // 8 s: two thirds of a turn
    const dynamics::FrameState s = circleAt(imu.at(k), kV, kW);
    const sensors::ImuSample m = sensors::idealImuSample(prev, s, kG);
    filter.propagate(m.t_ns, m.gyro, m.accel);
    prev = s;
  }
  const ImuState& x = filter.state();
  EXPECT_EQ(x.t_ns, prev.t_ns);
  EXPECT_LT(logSO3(x.R_w_i.transpose() * prev.R_w_f()).norm(), 1e-9);
  EXPECT_LT((x.v_w - prev.v_w).norm(), 1e-9);
  EXPECT_LT((x.p_w - prev.T_w_f.translation()).norm(), 1e-5);
  EXPECT_GT(prev.T_w_f.translation().norm(), 1.0);  // it did move
}

TEST(MsckfFilter, CovarianceGrowsWithTheContinuousNoise) {
  // at rest: vertical velocity variance sigma_a^2 t, vertical position sigma_a^2 t^3 / 3,
  // yaw sigma_yaw0^2 + sigma_g^2 t (the tilt couples only into the horizontal axes)
  ImuNoise noise;
  noise.gyro_random_walk = 0.0;
  noise.accel_random_walk = 0.0;
  MsckfParams p;
  MsckfFilter filter(p, ImuNoise{noise.gyro_noise_density, noise.accel_noise_density, 0.0, 0.0, kG},
                     testing::testRig(), testing::kFocal);
  filter.initialize(ImuState{});
  Eigen::Matrix<double, 15, 15> P0 = Eigen::Matrix<double, 15, 15>::Zero();
  P0(2, 2) = p.initial_sigma_yaw * p.initial_sigma_yaw;
  filter.setImuCovariance(P0);
  const RateSchedule imu(200.0);
  constexpr int kSteps = 200 * 10;
  for (int k = 1; k <= kSteps; ++k) filter.propagate(imu.at(k), Vec3::Zero(), Vec3(0, 0, kG));
  const double t = 10.0, sa2 = noise.accel_noise_density * noise.accel_noise_density;
  const MatX& P = filter.covariance();
  EXPECT_NEAR(P(8, 8), sa2 * t, 1e-9 * sa2 * t);
  EXPECT_NEAR(P(5, 5), sa2 * t * t * t / 3.0, 1e-3 * sa2 * t * t * t);
  const double sg2 = noise.gyro_noise_density * noise.gyro_noise_density;
  EXPECT_NEAR(P(2, 2), P0(2, 2) + sg2 * t, 1e-9);
  // and the mean stays at rest
  EXPECT_LT(filter.state().p_w.norm(), 1e-12);
}

class RecordingMark final : public ReadyMark {
 public:
  void ready() override { marked = true; }
  bool marked = false;
};

/// What an estimator context points to: default parameters, the test rig with T_b_imu = identity.
struct ContextParts {
  MsckfParams params;
  sensors::ImuParams imu_params;
  sensors::CameraParams camera;

  EstimatorContext context() const {
    EstimatorContext c;
    c.imu = &imu_params;
    c.camera = &camera;
    c.gravity = kG;
    c.T_b_cl = testing::testRig().T_i_cl;
    c.T_b_cr = testing::testRig().T_i_cr;
    return c;
  }
};

TEST(MsckfEstimator, AVisualResultReachesTheOutputOnlyWhenDelivered) {
  const testing::FigureEight path;
  const std::vector<Vec3> landmarks = testing::ringLandmarks(300, 7);
  const ContextParts parts;
  const EstimatorContext context = parts.context();
  Rng pixels = RandomStreams(3).stream("pixels");
  const StereoRig rig = testing::testRig();
  const FrontEnd front_end = [&](const StereoFrame& f, const Mat3&) {
    return testing::observe(landmarks, path.at(f.t_ns).T_w_f, rig, 1.0,
                            &pixels);  // T_b_imu = identity
  };
  MsckfEstimator est(context, parts.params, front_end, false);
  dynamics::FrameState prev = path.at(0);
  est.initialize({.t_ns = 0, .T_w_b = prev.T_w_f, .v_w = prev.v_w});
  const RateSchedule imu(200.0), camera_clock(30.0);
  std::vector<sensors::ImuSample> samples;
  std::int64_t frame = 0;
  // 2 s with every frame delivered at once
  for (int k = 1; k <= 400; ++k) {
    const dynamics::FrameState s = path.at(imu.at(k));
    samples.push_back(sensors::idealImuSample(prev, s, kG));
    est.addImu(samples.back());
    prev = s;
    while (camera_clock.at(frame) <= s.t_ns) {
      RecordingMark mark;
      const TimeNs t_c = camera_clock.at(frame);
      est.deliver(est.processFrame({.index = frame, .t_ns = t_c}, mark));
      EXPECT_TRUE(mark.marked);
      ++frame;
    }
  }
  ASSERT_EQ(est.status(), EstimatorStatus::kTracking);
  EXPECT_GT(est.lastUpdate().tracks_used, 0);

  // the IMU runs on past the next capture
  const TimeNs t_c = camera_clock.at(frame);
  for (int k = 401; imu.at(k) <= t_c + 20'000'000; ++k) {
    const dynamics::FrameState s = path.at(imu.at(k));
    samples.push_back(sensors::idealImuSample(prev, s, kG));
    est.addImu(samples.back());
    prev = s;
  }
  // a frame processed but not yet delivered changes nothing
  const TimeNs now = samples.back().t_ns + 2'000'000;
  const Estimate before = *est.estimate(now);
  RecordingMark mark;
  const VisualResult result = est.processFrame({.index = frame, .t_ns = t_c}, mark);
  const Estimate after = *est.estimate(now);
  EXPECT_EQ(before.T_w_b.matrix(), after.T_w_b.matrix());
  EXPECT_EQ(before.v_w, after.v_w);

  // once delivered: the delivered state propagated with the samples since its capture
  ASSERT_TRUE(result.has_pose);
  ImuState x = std::any_cast<ImuState>(result.extra);
  EXPECT_EQ(x.t_ns, t_c);
  for (const sensors::ImuSample& m : samples) propagateMean(x, m.t_ns, m.gyro, m.accel, kG);
  propagateMean(x, now, samples.back().gyro, samples.back().accel, kG);
  est.deliver(result);
  const Estimate delivered = *est.estimate(now);
  EXPECT_LT((delivered.T_w_b.translation() - x.p_w).norm(), 1e-12);
  EXPECT_LT(logSO3(delivered.T_w_b.linear().transpose() * x.R_w_i).norm(), 1e-12);
  EXPECT_NE(before.T_w_b.matrix(), delivered.T_w_b.matrix());
  // and it tracks the truth
  EXPECT_LT((delivered.T_w_b.translation() - path.at(now).T_w_f.translation()).norm(), 0.05);
}

// chi2_gating (shipped: true) rejects the tracks whose projected residual fails the 95 %
// test; off, every triangulated track is used. Both track a figure eight with 1 px noise.
TEST(MsckfEstimator, WithoutChi2GatingNoTrackIsRejectedByTheTest) {
  const testing::FigureEight path;
  const std::vector<Vec3> landmarks = testing::ringLandmarks(300, 7);
  for (const bool gating : {true, false}) {
    ContextParts parts;
    parts.params.chi2_gating = gating;
    const EstimatorContext context = parts.context();
    Rng pixels = RandomStreams(3).stream("pixels");
    const StereoRig rig = testing::testRig();
    const FrontEnd front_end = [&](const StereoFrame& f, const Mat3&) {
      return testing::observe(landmarks, path.at(f.t_ns).T_w_f, rig, 1.0, &pixels);
    };
    MsckfEstimator est(context, parts.params, front_end, false);
    dynamics::FrameState prev = path.at(0);
    est.initialize({.t_ns = 0, .T_w_b = prev.T_w_f, .v_w = prev.v_w});
    const RateSchedule imu(200.0), camera_clock(30.0);
    std::int64_t frame = 0;
    int used = 0, rejected = 0;
    for (int k = 1; k <= 400; ++k) {
      const dynamics::FrameState s = path.at(imu.at(k));
      est.addImu(sensors::idealImuSample(prev, s, kG));
      prev = s;
      while (camera_clock.at(frame) <= s.t_ns) {
        RecordingMark mark;
        const TimeNs t_c = camera_clock.at(frame);
        est.deliver(est.processFrame({.index = frame, .t_ns = t_c}, mark));
        used += est.lastUpdate().tracks_used;
        rejected += est.lastUpdate().rejected_gating;
        ++frame;
      }
    }
    ASSERT_EQ(est.status(), EstimatorStatus::kTracking) << gating;
    EXPECT_GT(used, 0) << gating;
    if (gating) {
      EXPECT_GT(rejected, 0);  // 5 % of the tracks fail the 95 % test by chance
    } else {
      EXPECT_EQ(rejected, 0);
    }
    const TimeNs now = imu.at(400);
    EXPECT_LT((est.estimate(now)->T_w_b.translation() - path.at(now).T_w_f.translation()).norm(),
              0.05)
        << gating;
  }
}

TEST(MsckfEstimator, IsLostWhileNoUpdateIsAcceptedAndRecovers) {
  const testing::FigureEight path;
  const std::vector<Vec3> landmarks = testing::ringLandmarks(300, 7);
  const ContextParts parts;
  const double lost_after_s = parts.params.lost_after_s;
  Rng pixels = RandomStreams(4).stream("pixels");
  bool blind = false;
  const FrontEnd front_end = [&](const StereoFrame& f, const Mat3&) {
    return blind ? std::vector<FeatureMeasurement>{}
                 : testing::observe(landmarks, path.at(f.t_ns).T_w_f, testing::testRig(), 1.0,
                                    &pixels);
  };
  MsckfEstimator est(parts.context(), parts.params, front_end, false);
  dynamics::FrameState prev = path.at(0);
  est.initialize({.t_ns = 0, .T_w_b = prev.T_w_f, .v_w = prev.v_w});
  const RateSchedule imu(200.0), camera_clock(30.0);
  std::int64_t frame = 0;
  // the status after each delivered frame, from `from_s` to `to_s`
  const auto run = [&](double from_s, double to_s) {
    std::vector<std::pair<double, EstimatorStatus>> statuses;
    for (std::int64_t k = imu.indexAtOrAfter(fromSeconds(from_s)); imu.at(k) <= fromSeconds(to_s);
         ++k) {
      const dynamics::FrameState s = path.at(imu.at(k));
      est.addImu(sensors::idealImuSample(prev, s, kG));
      prev = s;
      for (; camera_clock.at(frame) <= s.t_ns; ++frame) {
        RecordingMark mark;
        const TimeNs t_c = camera_clock.at(frame);
        est.deliver(est.processFrame({.index = frame, .t_ns = t_c}, mark));
        statuses.emplace_back(toSeconds(t_c), est.status());
        EXPECT_TRUE(est.estimate(t_c).has_value())
            << "the output goes on while lost, at " << toSeconds(t_c) << " s";
      }
    }
    return statuses;
  };
  for (const auto& [t, status] : run(0.005, 2.0))
    EXPECT_EQ(status, EstimatorStatus::kTracking) << t;
  blind = true;
  // the last accepted update was at most one frame before 2 s
  for (const auto& [t, status] : run(2.005, 4.0)) {
    if (t < 2.0 + lost_after_s - 0.05) {
      EXPECT_EQ(status, EstimatorStatus::kTracking) << t;
    } else if (t > 2.0 + lost_after_s + 0.05) {
      EXPECT_EQ(status, EstimatorStatus::kLost) << t;
    }
  }
  blind = false;
  const auto statuses = run(4.005, 5.0);
  EXPECT_EQ(statuses.back().second, EstimatorStatus::kTracking);
  EXPECT_LT((est.estimate(fromSeconds(5.0))->T_w_b.translation() -
             path.at(fromSeconds(5.0)).T_w_f.translation())
                .norm(),
            0.2);
}

}  // namespace
}  // namespace clb::estimation::msckf
