#include "clbench/estimation/orb/orb_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <memory>

#include <Eigen/Eigenvalues>

#include "clbench/core/log.hpp"
#include "clbench/estimation/baselines.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"
#include "clbench/sensors/imu_params.hpp"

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
  std::snprintf(buf, sizeof buf, ", body pitch %.3f roll %.3f deg", radToDeg(pitch), radToDeg(roll));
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

/// The heading prior's sigma is given for a gyro like the ADIS16448 (noise density 4e-4
/// rad/s/sqrt(Hz), bias random walk 3e-6 rad/s^2/sqrt(Hz)) and scales with the episode's
/// gyro by the larger ratio of the two: a gyro whose turn is noisier, or whose bias wanders
/// faster, is a weaker prior (the MPU6000's random walk, 3e-4, gives 100 times the sigma,
/// 30 deg: in effect none). The position prior's sigma likewise with the accelerometer
/// (the MPU6000's: 100 times again).
OrbParams withImuScaledPriors(OrbParams params, const EstimatorContext& context) {
  if (context.imu == nullptr) return params;
  // how much weaker a sensor is than the reference: the larger ratio of its figures, at least 1
  const auto weaker = [](double noise_density, double random_walk, double reference_noise, double reference_walk) {
    return std::max({1.0, noise_density / reference_noise, random_walk / reference_walk});
  };
  if (params.heading_prior_source == HeadingSource::kPrediction) {
    params.heading_prior_sigma_deg *=
        weaker(context.imu->gyroscope_noise_density, context.imu->gyroscope_random_walk, 4e-4, 3e-6);
  }
  params.position_prior_sigma_m *=
      weaker(context.imu->accelerometer_noise_density, context.imu->accelerometer_random_walk, 2.2563e-3, 8e-5);
  return params;
}

const char* stateName(TrackState s) {
  switch (s) {
    case TrackState::kInitializing: return "initializing";
    case TrackState::kTracked: return "tracked";
    case TrackState::kRelocalized: return "relocalized";
    case TrackState::kFailed: return "failed";
  }
  return "?";
}

class OrbEstimator final : public FusedPoseEstimator {
 public:
  OrbEstimator(const EstimatorContext& context, const char* name, const OrbParams& params, int budget,
               CandidateSelector selector, bool lazy_stereo)
      : FusedPoseEstimator(context, params.heading_prior_source == HeadingSource::kGyro),
        name_(name),
        slam_(withImuScaledPriors(params, context), *context.camera,
              context.streams.stream(std::string("estimator.") + name), budget,
              std::move(selector), lazy_stereo),
        T_b_cl_(context.T_b_cl),
        lost_after_(params.lost_after_failures) {
    // the pose's covariance, for the filter when it weighs it, and for the debug log
    slam_.setPoseCovariance(context.params->fusion.pose_covariance_scale > 0.0 || log::level() <= log::Level::kDebug);
  }

  ~OrbEstimator() override {
    const StageTimes& t = slam_.times();
    if (t.frames == 0) return;
    const double n = static_cast<double>(t.frames);
    log::info(name_, ": mean CPU ms per frame: detect ", t.detect_ms / n, ", stereo ", t.stereo_ms / n, ", track ",
              t.track_ms / n, ", mapping ", t.mapping_ms / n, ", relocalization ", t.reloc_ms / n, "; ", t.frames,
              " frames, ", t.keyframes, " keyframes, ", failed_frames_, " failed (", rest_frames_, " at rest), ", t.restarts, " new starts, ", t.loops, " loops closed, ", t.merges, " maps merged");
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
    const SE3 T_w_c_predicted = predictedPose(f.t_ns) * T_b_cl_;
    std::optional<HeadingReference> heading;
    if (const auto g = gyroReference(f.t_ns)) heading = HeadingReference{g->R_w_b * T_b_cl_.linear(), g->sigma_rad};
    const TrackOutcome out = slam_.process(*f.images, f.index, T_w_c_predicted, heading, [&mark] { mark.ready(); });
    if (log::level() <= log::Level::kDebug) {
      // a failed frame shows its last search: the pose the quality test refused (too few
      // inliers, or too far from the prediction), or no pose at all
      const bool posed = out.state == TrackState::kTracked || out.state == TrackState::kRelocalized;
      log::debug(name_, ": frame ", f.index, " t ", toSeconds(f.t_ns), " s: ", stateName(out.state), ", ", out.keypoints,
                 " keypoints, ", out.stereo, " stereo, ", out.candidates, " candidates, ", out.matched, " matched, ",
                 out.inliers, " inliers, ",
                 out.offset_m >= 0.0 ? "prediction off by " + std::to_string(out.offset_m) + " m" : std::string("no pose"),
                 out.keyframe ? ", keyframe" : "", out.at_rest ? ", at rest" : "", loopText(out), posed ? ", camera at " : "",
                 posed ? vectorText(out.T_w_c.translation()) : std::string(),
                 posed ? tiltText((out.T_w_c * T_b_cl_.inverse()).linear()) : std::string(),
                 posed && out.covariance_w_c ? ", position sigma " + std::to_string(1e3 * std::sqrt(out.covariance_w_c->topLeftCorner<3, 3>().selfadjointView<Eigen::Lower>().eigenvalues().maxCoeff())) + " mm" : std::string());
    }
    if (out.world_correction) reportWorldCorrection(*out.world_correction);
    switch (out.state) {
      case TrackState::kInitializing:
        reportStatus(EstimatorStatus::kInitializing);
        return std::nullopt;
      case TrackState::kFailed:
        ++failed_frames_;
        if (out.at_rest) {
          reportAtRest();
          ++rest_frames_;
        }
        if (++failures_ >= lost_after_) reportStatus(EstimatorStatus::kLost);
        return std::nullopt;
      case TrackState::kTracked:
      case TrackState::kRelocalized:
        failures_ = 0;
        if (out.covariance_w_c) reportPoseCovariance(poseCovarianceAfterOffset(*out.covariance_w_c, out.T_w_c.linear(), T_b_cl_.inverse()));
        return out.T_w_c * T_b_cl_.inverse();
    }
    return std::nullopt;
  }

 private:
  const char* name_;
  OrbSlam slam_;
  SE3 T_b_cl_;
  int lost_after_;
  int failures_ = 0;
  std::int64_t failed_frames_ = 0;
  std::int64_t rest_frames_ = 0;  ///< failed frames that showed the camera at rest
};

}  // namespace

std::unique_ptr<Estimator> makeOrbEstimator(const EstimatorContext& context) {
  return std::make_unique<OrbEstimator>(context, "orb", context.params->orb, 0, CandidateSelector{}, false);
}

std::unique_ptr<Estimator> makeGfEstimator(const EstimatorContext& context) {
  const GfParams& p = context.params->gf;
  // the candidates' whitened pose Jacobians (monocular: lazy stereo has no right match
  // yet), then the log-det selection under the budget
  auto rng = std::make_shared<Rng>(context.streams.stream("estimator.gf.selection"));
  const render::CameraParams camera = *context.camera;
  const gf::GoodFeatureParams selection = p.good_features;
  const double scale = p.stereo.scale_factor;
  CandidateSelector selector = [rng, camera, selection, scale](const std::vector<Candidate>& candidates, int budget) {
    std::vector<gf::FeatureJacobian> jacobians;
    jacobians.reserve(candidates.size());
    for (const Candidate& c : candidates) {
      jacobians.push_back(gf::projectionJacobian(c.p_c, camera, selection.pixel_sigma_px * std::pow(scale, c.level), false));
    }
    gf::GoodFeatureParams params = selection;
    params.budget = budget;
    const gf::SelectionResult chosen = gf::selectGoodFeatures(jacobians, params, rng.get());
    return std::vector<int>(chosen.selected.begin(), chosen.selected.end());
  };
  return std::make_unique<OrbEstimator>(context, "gf", p, p.good_features.budget, std::move(selector), p.lazy_stereo);
}

}  // namespace clb::estimation::orb
