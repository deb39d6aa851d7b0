#include "clbench/estimation/direct/direct_estimator.hpp"

#include "clbench/core/error.hpp"
#include "clbench/estimation/estimator_registry.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/direct/odometry.hpp"

namespace clb::estimation::direct {

namespace {

class DirectEstimator final : public FusedPoseEstimator {
 public:
  DirectEstimator(const EstimatorContext& context, const DirectEstimatorParams& params)
      : FusedPoseEstimator(context, params.fusion),
        odometry_(params.odometry, context.requireCamera()),
        T_b_cl_(context.T_b_cl),
        tracking_prior_(params.tracking_prior) {}
  bool usesImages() const override { return true; }

 protected:
  /// Tracks frame `f`; once its pose is final (marked ready), the mapping work runs: it
  /// keeps the resource busy but does not delay the pose's delivery.
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark& mark) override {
    CLB_CHECK(f.images != nullptr, "the direct estimator needs the stereo images");
    // the prior: the motion model, or the last visual pose moved by the filter's motion
    // since its capture
    SE3 T_w_b_prior = motionModelPose();
    if (tracking_prior_ == TrackingPrior::kImu) {
      T_w_b_prior = predictedPose(f.t_ns);
      if (last_) T_w_b_prior = last_->second * predictedPose(last_->first).inverse() * T_w_b_prior;
    }
    const TrackResult r = odometry_.track(*f.images, T_w_b_prior * T_b_cl_);
    std::optional<SE3> T_w_b;
    if (r.tracking) {
      T_w_b = r.T_w_c * T_b_cl_.inverse();
      last_ = {f.t_ns, *T_w_b};
    } else {
      last_.reset();
      reportStatus(EstimatorStatus::kLost);
    }
    mark.ready();
    odometry_.finishFrame(*f.images);
    return T_w_b;
  }

 private:
  DirectOdometry odometry_;
  SE3 T_b_cl_;
  TrackingPrior tracking_prior_;
  std::optional<std::pair<TimeNs, SE3>> last_;  // capture time and pose of the last tracked frame
};

}  // namespace

void DirectEstimatorParams::visit(config::Visitor& v) {
  odometry.visit(v);
  visitTrackingPrior(v, tracking_prior);
  v.field("fusion", fusion, {.doc = kFusionFieldDoc});
}

std::unique_ptr<Estimator> makeDirectEstimator(const EstimatorContext& context,
                                               const DirectEstimatorParams& params) {
  return std::make_unique<DirectEstimator>(context, params);
}

namespace {
const EstimatorRegistration kDirect(
    "direct",
    "the semi-direct stereo odometry after SVO 2.0, loosely coupled "
    "(docs/estimators/direct.md)",
    makeDirectEstimator);
}  // namespace

}  // namespace clb::estimation::direct
