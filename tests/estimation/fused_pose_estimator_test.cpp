// FusedPoseEstimator's world correction (a loop closure moving the estimate's world frame):
// predicted at once, applied to the filter on delivery.
#include <gtest/gtest.h>

#include "clbench/estimation/fused_pose_estimator.hpp"

namespace clb::estimation {
namespace {

struct NoMark final : ReadyMark {
  void ready() override {}
};

/// Measures the pose it is told to; reports a world correction on the frames it is told to.
class ScriptedEstimator final : public FusedPoseEstimator {
 public:
  using FusedPoseEstimator::FusedPoseEstimator;
  bool usesImages() const override { return false; }
  SE3 pose = SE3::Identity();
  std::optional<SE3> correction;
  SE3 prediction() const { return predictedPose(last_t_); }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark& mark) override {
    mark.ready();
    last_t_ = f.t_ns;
    if (correction) reportWorldCorrection(*correction);
    return pose;
  }

 private:
  TimeNs last_t_ = 0;
};

TEST(FusedPoseEstimator, AWorldCorrectionIsPredictedAtOnceAndAppliedOnDelivery) {
  const EstimatorContext context;
  ScriptedEstimator e(context, FusionParams{});
  e.initialize(InitialState{});
  const double g = context.gravity;
  for (int k = 1; k <= 40; ++k)
    e.addImu(sensors::ImuSample{fromSeconds(0.005 * k), Vec3::Zero(), Vec3(0, 0, g)});
  NoMark mark;
  // frame 1 measures the body where it is (the origin), in the old world frame, and moves
  // the world: the corrected world has the body at C * old
  const SE3 C = makeSE3(rotationFromYaw(0.5), Vec3(1.0, -2.0, 0.0));
  e.correction = C;
  const VisualResult r1 = e.processFrame(StereoFrame{.index = 1, .t_ns = fromSeconds(0.1)}, mark);
  ASSERT_TRUE(r1.world_correction.has_value());
  // not delivered yet: the filter is still in the old frame, the prediction already in the new
  EXPECT_LT(e.estimate(fromSeconds(0.2))->T_w_b.translation().norm(), 1e-6);
  e.correction.reset();
  e.pose = C;  // frame 2, in the corrected world
  const VisualResult r2 = e.processFrame(StereoFrame{.index = 2, .t_ns = fromSeconds(0.15)}, mark);
  EXPECT_LT((e.prediction().translation() - C.translation()).norm(), 1e-6);
  EXPECT_FALSE(r2.world_correction.has_value());
  e.deliver(r1);
  const Estimate after = *e.estimate(fromSeconds(0.2));
  EXPECT_LT((after.T_w_b.translation() - C.translation()).norm(), 1e-6);
  EXPECT_LT(angleBetween(Quat(after.T_w_b.linear()), Quat(C.linear())), 1e-6);
  // delivered: the prediction no longer adds the correction a second time
  EXPECT_LT((e.prediction().translation() - C.translation()).norm(), 1e-6);
  e.deliver(r2);
  EXPECT_LT((e.estimate(fromSeconds(0.2))->T_w_b.translation() - C.translation()).norm(), 1e-6);
}

/// Measures the poses it is given, one per frame (none: a frame without a pose).
class PoseListEstimator final : public FusedPoseEstimator {
 public:
  using FusedPoseEstimator::FusedPoseEstimator;
  bool usesImages() const override { return false; }
  std::optional<SE3> next;
  std::optional<SE3> correction;
  SE3 motionModel() const { return motionModelPose(); }

 protected:
  std::optional<SE3> measure(const StereoFrame&, ReadyMark& mark) override {
    mark.ready();
    if (correction) reportWorldCorrection(*correction);
    return next;
  }
};

TEST(FusedPoseEstimator, TheMotionModelMovesTheLastPoseByTheLastStepOncePerFrame) {
  const EstimatorContext context;
  PoseListEstimator e(context, FusionParams{});
  const SE3 start = makeSE3(rotationFromYaw(0.2), Vec3(1.0, 2.0, 0.0));
  e.initialize(InitialState{.T_w_b = start});
  EXPECT_TRUE(e.motionModel().isApprox(start));  // nothing measured: the initial pose
  NoMark mark;
  auto frame = [&](std::int64_t k, std::optional<SE3> pose) {
    e.next = pose;
    return e.processFrame(StereoFrame{.index = k, .t_ns = fromSeconds(0.1 * k)}, mark);
  };
  const SE3 step = makeSE3(rotationFromYaw(0.05), Vec3(0.1, 0.01, 0.0));
  const SE3 p1 = start * step, p2 = p1 * step;
  frame(1, p1);
  EXPECT_TRUE(e.motionModel().isApprox(p1));  // one pose: no motion yet
  frame(2, p2);
  EXPECT_TRUE(e.motionModel().isApprox(p2 * step, 1e-12));
  // the filter plays no part: IMU samples that say the body spins leave the model alone
  for (int k = 1; k <= 40; ++k)
    e.addImu(sensors::ImuSample{fromSeconds(0.2 + 0.005 * k), Vec3(0, 0, 3.0), Vec3(2.0, 0, 9.8)});
  EXPECT_TRUE(e.motionModel().isApprox(p2 * step, 1e-12));
  // a frame without a pose forgets the motion; the next pose starts it again
  frame(3, std::nullopt);
  EXPECT_TRUE(e.motionModel().isApprox(p2));
  const SE3 p4 = p2 * step * step;
  frame(4, p4);
  EXPECT_TRUE(e.motionModel().isApprox(p4));
  // a world correction moves the model with the map; the step stays the body's
  const SE3 p5 = p4 * step;
  const SE3 C = makeSE3(rotationFromYaw(-0.4), Vec3(-3.0, 0.5, 0.0));
  e.correction = C;
  frame(5, p5);
  EXPECT_TRUE(e.motionModel().isApprox(C * p5 * step, 1e-12));
}

}  // namespace
}  // namespace clb::estimation
