#include "clbench/estimation/orb/orb_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <memory>

#include "clbench/core/log.hpp"
#include "clbench/estimation/estimator_registry.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"

namespace clb::estimation::orb {

namespace {

std::string vectorText(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", v.x(), v.y(), v.z());
  return buf;
}

/// The body's pitch and roll (R = Rz Ry Rx) in degrees: what a tilted map shows.
std::string tiltText(const Mat3& R_w_b) {
  char buf[96];
  const double pitch = std::asin(std::clamp(-R_w_b(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R_w_b(2, 1), R_w_b(2, 2));
  std::snprintf(buf, sizeof buf, ", body pitch %.3f roll %.3f deg", radToDeg(pitch),
                radToDeg(roll));
  return buf;
}

/// A closed loop's correction of the estimate's world frame, or nothing.
std::string loopText(const TrackOutcome& out) {
  if (!out.world_correction) return {};
  const SE3 T_w_c_new = *out.world_correction * out.T_w_c;
  char buf[128];
  std::snprintf(buf, sizeof buf, ", loop closed: camera moved %.3f m, turned %.2f deg",
                (T_w_c_new.translation() - out.T_w_c.translation()).norm(),
                radToDeg(Eigen::AngleAxisd(out.world_correction->linear()).angle()));
  return buf;
}

const char* stateName(TrackState s) {
  switch (s) {
    case TrackState::kInitializing:
      return "initializing";
    case TrackState::kTracked:
      return "tracked";
    case TrackState::kRelocalized:
      return "relocalized";
    case TrackState::kFailed:
      return "failed";
  }
  return "?";
}

class OrbEstimator final : public FusedPoseEstimator {
 public:
  OrbEstimator(const EstimatorContext& context, const char* name, const OrbEstimatorParams& params,
               int budget, CandidateSelector selector, bool lazy_stereo)
      : FusedPoseEstimator(context, params.fusion, params.tracking_prior == TrackingPrior::kImu),
        name_(name),
        tracking_prior_(params.tracking_prior),
        slam_(withTrackingPrior(params), context.requireCamera(),
              context.streams.stream(std::string("estimator.") + name), budget, std::move(selector),
              lazy_stereo),
        T_b_cl_(context.T_b_cl),
        lost_after_(params.slam.lost_after_failures) {}

  ~OrbEstimator() override {
    const StageTimes& t = slam_.times();
    if (t.frames == 0) return;
    const double n = static_cast<double>(t.frames);
    log::info(name_, ": mean CPU ms per frame: detect ", t.detect_ms / n, ", stereo ",
              t.stereo_ms / n, ", track ", t.track_ms / n, ", mapping ", t.mapping_ms / n,
              ", relocalization ", t.reloc_ms / n, "; ", t.frames, " frames, ", t.keyframes,
              " keyframes, ", failed_frames_, " failed, ", t.restarts, " new starts, ", t.loops,
              " loops closed, ", t.merges, " maps merged");
  }
  OrbEstimator(const OrbEstimator&) = delete;
  OrbEstimator& operator=(const OrbEstimator&) = delete;

  bool usesImages() const override { return true; }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark& mark) override {
    if (!f.images) {
      mark.ready();
      reportStatus(EstimatorStatus::kLost);
      return std::nullopt;
    }
    const bool imu = tracking_prior_ == TrackingPrior::kImu;
    const SE3 T_w_c_predicted = (imu ? predictedPose(f.t_ns) : motionModelPose()) * T_b_cl_;
    std::optional<HeadingReference> heading;
    if (const auto g = gyroReference(f.t_ns))  // only with the imu prior
      heading = HeadingReference{g->R_w_b * T_b_cl_.linear(), g->sigma_rad};
    const TrackOutcome out = slam_.process(*f.images, f.index, T_w_c_predicted, heading, mark);
    if (log::level() <= log::Level::kDebug) {
      // a failed frame shows its last search: the pose the quality test refused (too few
      // inliers, or too far from the prediction), or no pose at all
      const bool posed = out.state == TrackState::kTracked || out.state == TrackState::kRelocalized;
      log::debug(name_, ": frame ", f.index, " t ", toSeconds(f.t_ns), " s: ", stateName(out.state),
                 ", ", out.keypoints, " keypoints, ", out.stereo, " stereo, ", out.candidates,
                 " candidates, ", out.matched, " matched, ", out.inliers, " inliers, ",
                 out.offset_m >= 0.0 ? "prediction off by " + std::to_string(out.offset_m) + " m"
                                     : std::string("no pose"),
                 out.keyframe ? ", keyframe" : "", loopText(out), posed ? ", camera at " : "",
                 posed ? vectorText(out.T_w_c.translation()) : std::string(),
                 posed ? tiltText((out.T_w_c * T_b_cl_.inverse()).linear()) : std::string());
    }
    if (out.world_correction) reportWorldCorrection(*out.world_correction);
    switch (out.state) {
      case TrackState::kInitializing:
        reportStatus(EstimatorStatus::kInitializing);
        return std::nullopt;
      case TrackState::kFailed:
        ++failed_frames_;
        if (++failures_ >= lost_after_) reportStatus(EstimatorStatus::kLost);
        return std::nullopt;
      case TrackState::kTracked:
      case TrackState::kRelocalized:
        failures_ = 0;
        return out.T_w_c * T_b_cl_.inverse();
    }
    return std::nullopt;
  }

 private:
  /// The SLAM core's parameters under `tracking_prior`: motion_model takes no tilt or
  /// heading prior from the IMU.
  static OrbParams withTrackingPrior(const OrbEstimatorParams& p) {
    OrbParams slam = p.slam;
    if (p.tracking_prior == TrackingPrior::kMotionModel)
      slam.tilt_prior_sigma_deg = slam.heading_prior_sigma_deg = 0.0;
    return slam;
  }

  const char* name_;
  TrackingPrior tracking_prior_;
  OrbSlam slam_;
  SE3 T_b_cl_;
  int lost_after_;
  int failures_ = 0;
  std::int64_t failed_frames_ = 0;
};

}  // namespace

std::unique_ptr<Estimator> makeOrbEstimator(const EstimatorContext& context,
                                            const OrbEstimatorParams& params) {
  return std::make_unique<OrbEstimator>(context, "orb", params, 0, CandidateSelector{}, false);
}

std::unique_ptr<Estimator> makeGfEstimator(const EstimatorContext& context, const GfParams& p) {
  // the candidates' whitened pose Jacobians (monocular: lazy stereo has no right match
  // yet), then the log-det selection under the budget
  auto rng = std::make_shared<Rng>(context.streams.stream("estimator.gf.selection"));
  const sensors::CameraParams camera = context.requireCamera();
  const gf::GoodFeatureParams selection = p.good_features;
  const double scale = p.orb.slam.stereo.scale_factor;
  CandidateSelector selector = [rng, camera, selection, scale](
                                   const std::vector<Candidate>& candidates, int budget) {
    std::vector<gf::FeatureJacobian> jacobians;
    jacobians.reserve(candidates.size());
    for (const Candidate& c : candidates) {
      jacobians.push_back(gf::projectionJacobian(
          c.p_c, camera, selection.pixel_sigma_px * std::pow(scale, c.level), false));
    }
    gf::GoodFeatureParams params = selection;
    params.budget = budget;
    const gf::SelectionResult chosen = gf::selectGoodFeatures(jacobians, params, rng.get());
    return std::vector<int>(chosen.selected.begin(), chosen.selected.end());
  };
  return std::make_unique<OrbEstimator>(context, "gf", p.orb, p.good_features.budget,
                                        std::move(selector), p.lazy_stereo);
}

namespace {
const EstimatorRegistration kOrb(
    "orb",
    "the ORB-SLAM2 stereo design, loosely coupled with the fusion filter "
    "(docs/estimators/orb.md)",
    makeOrbEstimator);
const EstimatorRegistration kGf(
    "gf",
    "orb with good-feature matching under a budget and lazy stereo, after Zhao & Vela "
    "(docs/estimators/orb.md)",
    makeGfEstimator);
}  // namespace

}  // namespace clb::estimation::orb
