#include "clbench/estimation/fusion_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "clbench/core/random.hpp"

namespace clb::estimation {
namespace {

constexpr double kG = 9.8;

/// A body driving a circle in the plane: radius r, angular rate w, speed r*w, heading
/// along the velocity. Exact pose, velocity and ideal IMU readings.
struct Circle {
  double r = 2.0, w = 0.5;
  SE3 pose(double t) const {
    return makeSE3(rotationFromYaw(w * t + kPi / 2),
                   Vec3(r * std::cos(w * t), r * std::sin(w * t), 0.0));
  }
  Vec3 velocity(double t) const { return r * w * Vec3(-std::sin(w * t), std::cos(w * t), 0.0); }
  Vec3 gyro() const { return Vec3(0, 0, w); }
  // centripetal r w^2 toward the centre, which is to the body's left (+y), plus +g up
  Vec3 accel() const { return Vec3(0.0, r * w * w, kG); }
};

FusionParams params() {
  FusionParams p;
  p.imu.gravity = kG;
  return p;
}

TEST(FusionFilter, DeadReckoningFollowsAnExactCircle) {
  const Circle c;
  FusionFilter f(params());
  f.initialize(0, c.pose(0), c.velocity(0));
  const RateSchedule imu(200.0);
  for (int k = 1; k <= 200 * 10; ++k) f.addImu(imu.at(k), c.gyro(), c.accel());
  const SE3 expected = c.pose(10.0);
  EXPECT_LT((f.state().p_w - expected.translation()).norm(), 5e-3);
  EXPECT_LT(angleBetween(f.state().q_w_b, Quat(expected.linear())), 1e-9);
}

TEST(FusionFilter, StateAtAPastTimeFollowsTheCircle) {
  const Circle c;
  FusionFilter f(params());
  f.initialize(0, c.pose(0), c.velocity(0));
  const RateSchedule imu(200.0);
  for (int k = 1; k <= 200; ++k) f.addImu(imu.at(k), c.gyro(), c.accel());
  // between two samples and on one: close to the exact circle; at the latest: the state
  for (const double t : {0.5012, 0.75}) {
    const FusionState s = f.stateAt(fromSeconds(t));
    EXPECT_EQ(s.t_ns, fromSeconds(t));
    EXPECT_LT((s.p_w - c.pose(t).translation()).norm(), 1e-3) << t;
    EXPECT_LT(angleBetween(s.q_w_b, Quat(c.pose(t).linear())), 1e-9) << t;
  }
  EXPECT_EQ(f.stateAt(imu.at(200)).p_w, f.state().p_w);
}

TEST(FusionFilter, PoseUpdatesRemoveBiasesAndDrift) {
  const Circle c;
  FusionFilter f(params());
  f.initialize(0, c.pose(0), c.velocity(0));
  const Vec3 b_g(0.01, -0.02, 0.015), b_a(0.1, -0.05, 0.08);
  Rng rng = RandomStreams(3).stream("test");
  const RateSchedule imu(200.0);
  for (int k = 1; k <= 200 * 30; ++k) {
    const TimeNs t = imu.at(k);
    f.addImu(t, c.gyro() + b_g, c.accel() + b_a);
    if (k % 7 == 0) {  // about 30 Hz, stamped now
      SE3 z = c.pose(toSeconds(t));
      z.translation() += Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.005;
      ASSERT_EQ(f.addPose(t, z), MeasurementOutcome::kApplied);
    }
  }
  const SE3 truth = c.pose(30.0);
  EXPECT_LT((f.state().p_w - truth.translation()).norm(), 0.01);
  EXPECT_LT((f.state().b_g - b_g).norm(), 2e-3);
  EXPECT_LT((f.state().b_a.head<2>() - b_a.head<2>()).norm(), 0.03);
  const Mat15& P = f.state().P;
  EXPECT_LT((P - P.transpose()).norm(), 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat15>(P).eigenvalues().minCoeff(), 0.0);
}

TEST(FusionFilter, DelayedPoseEqualsAPoseAppliedOnTime) {
  // the same poses, once at their stamps and once 50 ms late: the final states agree
  const Circle c;
  FusionFilter on_time(params()), late(params());
  on_time.initialize(0, c.pose(0), c.velocity(0));
  late.initialize(0, c.pose(0), c.velocity(0));
  const Vec3 b_g(0.02, 0.0, -0.01);
  const RateSchedule imu(200.0), camera(30.0);
  std::vector<std::pair<TimeNs, SE3>> pending;
  std::int64_t next_frame = 1;
  for (int k = 1; k <= 200 * 5; ++k) {
    const TimeNs t = imu.at(k);
    on_time.addImu(t, c.gyro() + b_g, c.accel());
    late.addImu(t, c.gyro() + b_g, c.accel());
    // camera frames between IMU samples: mid-interval stamps
    while (camera.at(next_frame) <= t) {
      const TimeNs t_cap = camera.at(next_frame++);
      const SE3 z = c.pose(toSeconds(t_cap));
      pending.emplace_back(t_cap, z);
    }
    // on time: as soon as the IMU has reached the stamp
    for (auto& [t_cap, z] : pending) {
      if (t_cap <= t && t_cap > t - imu.at(1)) on_time.addPose(t_cap, z);
    }
    // late: 50 ms after capture
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->first + 50 * kNsPerMs <= t) {
        EXPECT_EQ(late.addPose(it->first, it->second), MeasurementOutcome::kApplied);
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
  }
  // flush what is still pending into `late` so both saw every measurement
  for (auto& [t_cap, z] : pending) late.addPose(t_cap, z);
  EXPECT_LT((on_time.state().p_w - late.state().p_w).norm(), 1e-9);
  EXPECT_LT((on_time.state().b_g - late.state().b_g).norm(), 1e-9);
  EXPECT_LT((on_time.state().P - late.state().P).norm(), 1e-9);
}

// A loop closure moves the estimate's world frame: the filter corrected halfway gives the
// state of a filter that saw the corrected world from the start (poses 50 ms late, so some
// are in the history when the correction comes).
TEST(FusionFilter, AWorldCorrectionEqualsRunningInTheCorrectedWorld) {
  const Circle c;
  const SE3 T_new_old = makeSE3(rotationFromYaw(0.2), Vec3(0.5, -0.3, 0.02));
  const Vec3 b_g(0.01, 0.0, -0.02);
  const FusionParams p = params();
  FusionFilter corrected(p), reference(p);
  corrected.initialize(0, c.pose(0), c.velocity(0));
  reference.initialize(0, T_new_old * c.pose(0), T_new_old.linear() * c.velocity(0));
  const RateSchedule imu(200.0), camera(30.0);
  int frame = 1;
  bool moved = false;
  for (int k = 1; k <= 200 * 6; ++k) {
    const TimeNs t = imu.at(k);
    corrected.addImu(t, c.gyro() + b_g, c.accel());
    reference.addImu(t, c.gyro() + b_g, c.accel());
    if (!moved && t >= fromSeconds(3.0)) {
      corrected.applyWorldCorrection(T_new_old);
      moved = true;
      EXPECT_LT((corrected.state().p_w - reference.state().p_w).norm(), 1e-9);
    }
    while (camera.at(frame) + fromSeconds(0.05) <= t) {
      const SE3 z = c.pose(toSeconds(camera.at(frame)));
      corrected.addPose(camera.at(frame), moved ? T_new_old * z : z);
      reference.addPose(camera.at(frame), T_new_old * z);
      ++frame;
    }
  }
  ASSERT_TRUE(moved);
  const FusionState a = corrected.state(), b = reference.state();
  EXPECT_LT((a.p_w - b.p_w).norm(), 1e-9);
  EXPECT_LT((a.v_w - b.v_w).norm(), 1e-9);
  EXPECT_LT(angleBetween(a.q_w_b, b.q_w_b), 1e-9);
  EXPECT_LT((a.b_g - b.b_g).norm(), 1e-9);
  EXPECT_LT((a.P - b.P).norm(), 1e-9 * b.P.norm());
  // and the correction moved the state: the uncorrected filter is where the old world has it
  EXPECT_GT((a.p_w - c.pose(6.0).translation()).norm(), 0.3);
}

TEST(FusionFilter, RejectsMeasurementsOutsideTheHistory) {
  FusionParams p = params();
  p.history_s = 0.5;
  FusionFilter f(p);
  f.initialize(0, SE3::Identity(), Vec3::Zero());
  const RateSchedule imu(100.0);
  for (int k = 1; k <= 200; ++k) f.addImu(imu.at(k), Vec3::Zero(), Vec3(0, 0, kG));
  EXPECT_EQ(f.addPose(fromSeconds(0.1), SE3::Identity()), MeasurementOutcome::kTooOld);
  EXPECT_EQ(f.addPose(fromSeconds(2.005), SE3::Identity()), MeasurementOutcome::kPending);
  EXPECT_EQ(f.addPose(fromSeconds(1.9), SE3::Identity()), MeasurementOutcome::kApplied);
  // a pending pose is applied when the IMU passes its stamp: this one pulls the
  // position toward x = 1, so the state moves once the next sample arrives
  EXPECT_EQ(f.addPose(fromSeconds(2.015), makeSE3(Mat3::Identity(), Vec3(1, 0, 0))),
            MeasurementOutcome::kPending);
  const double x_before = f.state().p_w.x();
  f.addImu(fromSeconds(2.01), Vec3::Zero(), Vec3(0, 0, kG));
  EXPECT_DOUBLE_EQ(f.state().p_w.x(), x_before);  // 2.015 not reached yet
  f.addImu(fromSeconds(2.02), Vec3::Zero(), Vec3(0, 0, kG));
  EXPECT_GT(f.state().p_w.x(), 0.1);
  // at rest with ideal readings the state stays put until then
  EXPECT_LT(std::abs(f.state().p_w.y()), 1e-9);
  const FusionState ahead = f.predict(fromSeconds(2.1));
  EXPECT_EQ(ahead.t_ns, fromSeconds(2.1));
  EXPECT_NEAR(ahead.p_w.y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace clb::estimation
