// The loosely coupled designs' tracking prior: with `tracking_prior: motion_model` (the
// published designs) the visual tracker of orb, gf and direct reads nothing of the fusion
// filter, so two IMU streams that disagree give the same visual poses to the bit; with
// `imu` it predicts from the filter, and they differ.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/experiment.hpp"
#include "rendered_office.hpp"

namespace clb::estimation {
namespace {

struct NoMark final : ReadyMark {
  void ready() override {}
};

constexpr int kFrames = 12;
constexpr double kFramePeriodS = 1.0 / 30.0;
constexpr double kSpeedMps = 0.5;

/// The body driving straight along +x from the origin at kSpeedMps.
SE3 bodyAt(double t_s) {
  SE3 T = SE3::Identity();
  T.translation() = Vec3(kSpeedMps * t_s, 0.0, 0.0);
  return T;
}

/// The visual poses of estimator `id` (with `tracking_prior`) on the frames, fed the IMU of
/// a body driving straight, its gyro biased by `gyro_bias_z` rad/s about z.
std::vector<SE3> visualPoses(
    const std::string& id, const std::string& tracking_prior, double gyro_bias_z,
    const std::vector<std::shared_ptr<const sensors::StereoCapture>>& frames) {
  const std::string prior_key =
      id == "gf" ? "estimator.orb.tracking_prior" : "estimator.tracking_prior";
  const sim::Experiment ex =
      sim::loadExperiment("default", {"estimator=" + id, prior_key + "=" + tracking_prior},
                          std::string(CLBENCH_SOURCE_DIR) + "/configs");
  const EstimatorContext context{.imu = &ex.imu,
                                 .camera = &ex.camera,
                                 .T_b_imu = ex.robot.imu_mount.T_b_s(),
                                 .T_b_cl = ex.robot.left_camera_mount.T_b_s(),
                                 .T_b_cr = ex.robot.T_b_right_camera(),
                                 .gravity = ex.robot.gravity,
                                 .streams = RandomStreams(1)};
  std::unique_ptr<Estimator> est = ex.estimator.create(context);
  est->initialize({.t_ns = 0, .T_w_b = bodyAt(0.0), .v_w = Vec3(kSpeedMps, 0.0, 0.0)});
  const Mat3 R_imu_b = context.T_b_imu.linear().transpose();
  NoMark mark;
  std::vector<SE3> poses;
  TimeNs t_imu = 0;
  for (int k = 1; k <= kFrames; ++k) {
    const TimeNs t_frame = fromSeconds(k * kFramePeriodS);
    for (; t_imu + fromSeconds(0.005) <= t_frame;) {
      t_imu += fromSeconds(0.005);
      est->addImu({t_imu, R_imu_b * Vec3(0.0, 0.0, gyro_bias_z),
                   R_imu_b * Vec3(0.0, 0.0, ex.robot.gravity)});
    }
    const VisualResult r = est->processFrame(
        StereoFrame{.index = k, .t_ns = t_frame, .images = frames[static_cast<std::size_t>(k - 1)]},
        mark);
    est->deliver(r);
    if (r.has_pose) poses.push_back(r.T_w_b);
  }
  return poses;
}

TEST(TrackingPrior, TheMotionModelFormReadsNothingOfTheFusionFilter) {
  const sim::Experiment e =
      sim::loadExperiment("default", {}, std::string(CLBENCH_SOURCE_DIR) + "/configs");
  const testing::RenderedOffice office;
  const SE3 T_b_cl = e.robot.left_camera_mount.T_b_s();
  std::vector<std::shared_ptr<const sensors::StereoCapture>> frames;
  Rng noise(7);
  for (int k = 1; k <= kFrames; ++k) {
    frames.push_back(std::make_shared<const sensors::StereoCapture>(
        office.renderer->renderStereo(bodyAt(k * kFramePeriodS) * T_b_cl, noise, false)));
  }
  for (const std::string id : {"orb", "gf", "direct"}) {
    SCOPED_TRACE(id);
    const std::vector<SE3> a = visualPoses(id, "motion_model", 0.0, frames);
    const std::vector<SE3> b = visualPoses(id, "motion_model", 0.5, frames);
    ASSERT_GE(a.size(), static_cast<std::size_t>(kFrames - 2));
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].matrix(), b[i].matrix()) << i;
    // the control: with the IMU prior the same disagreement shows in the poses
    const std::vector<SE3> c = visualPoses(id, "imu", 0.0, frames);
    const std::vector<SE3> d = visualPoses(id, "imu", 0.5, frames);
    bool differ = c.size() != d.size();
    for (std::size_t i = 0; !differ && i < c.size(); ++i) differ = c[i].matrix() != d[i].matrix();
    EXPECT_TRUE(differ);
  }
}

}  // namespace
}  // namespace clb::estimation
