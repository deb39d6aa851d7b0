#include "clbench/estimation/orb/orb_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <Eigen/Geometry>

#include "clbench/core/log.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/baselines.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"

namespace clb::estimation::orb {

namespace {

class OrbEstimator final : public FusedPoseEstimator {
 public:
  OrbEstimator(const EstimatorContext& context, const char* name, const OrbParams& params, int budget,
               CandidateSelector selector, bool lazy_stereo)
      : FusedPoseEstimator(context),
        name_(name),
        slam_(params, *context.camera, context.streams.stream(std::string("estimator.") + name), budget,
              std::move(selector), lazy_stereo),
        T_b_cl_(context.T_b_cl),
        T_b_imu_(context.T_b_imu),
        gravity_(context.gravity),
        level_window_ns_(fromSeconds(params.start_level_window_s)),
        level_tolerance_rad_(degToRad(params.start_gravity_tolerance_deg)),
        lost_after_(params.lost_after_failures) {}

  ~OrbEstimator() override {
    const StageTimes& t = slam_.times();
    if (t.frames == 0) return;
    const double n = static_cast<double>(t.frames);
    log::info(name_, ": mean CPU ms per frame: detect ", t.detect_ms / n, ", stereo ", t.stereo_ms / n, ", track ",
              t.track_ms / n, ", mapping ", t.mapping_ms / n, ", relocalization ", t.reloc_ms / n, "; ", t.frames,
              " frames, ", t.keyframes, " keyframes, ", failed_frames_, " failed");
  }
  OrbEstimator(const OrbEstimator&) = delete;
  OrbEstimator& operator=(const OrbEstimator&) = delete;

  bool usesImages() const override { return true; }

  void initialize(const InitialState& s) override {
    FusedPoseEstimator::initialize(s);
    start_ = s;
    levelled_ = s.v_w.norm() > 0.0 || level_window_ns_ <= 0;  // only a start at rest is levelled
    accel_sum_ = Vec3::Zero();
    gyro_sum_ = Vec3::Zero();
    samples_ = 0;
    first_imu_ns_ = -1;
  }

  void addImu(const sensors::ImuSample& m) override {
    FusedPoseEstimator::addImu(m);
    if (levelled_) return;
    if (first_imu_ns_ < 0) first_imu_ns_ = m.t_ns;
    accel_sum_ += m.accel;
    gyro_sum_ += m.gyro;
    ++samples_;
  }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark& mark) override {
    if (!f.images) {
      mark.ready();
      reportStatus(EstimatorStatus::kLost);
      return std::nullopt;
    }
    if (!levelled_) {
      // the map waits for the IMU at rest: a start attitude it contradicts is re-levelled
      if (samples_ == 0 || f.t_ns - first_imu_ns_ < level_window_ns_) {
        mark.ready();
        reportStatus(EstimatorStatus::kInitializing);
        return std::nullopt;
      }
      levelStart(f.t_ns);
    }
    const SE3 T_w_c_predicted = predictedPose(f.t_ns) * T_b_cl_;
    const TrackOutcome out = slam_.process(*f.images, f.index, f.t_ns, T_w_c_predicted, [&mark] { mark.ready(); });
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
  /// At rest the mean specific force points up: when it is more than the tolerance off the
  /// start attitude's +z, the attitude is rotated (least rotation, heading kept) to agree,
  /// and the filter restarts from it at `t_ns` (still at rest).
  void levelStart(TimeNs t_ns) {
    levelled_ = true;
    const double n = static_cast<double>(samples_);
    const Vec3 f_imu = accel_sum_ / n;
    // not at rest (turning, or the specific force far from gravity): keep the given start
    if (gyro_sum_.norm() / n > 0.05 || std::abs(f_imu.norm() - gravity_) > 0.1 * gravity_) return;
    const SE3 T_w_imu = start_.T_w_b * T_b_imu_;
    const Vec3 up = (T_w_imu.linear() * f_imu).normalized();
    const double tilt = std::acos(std::clamp(up.z(), -1.0, 1.0));
    if (tilt <= level_tolerance_rad_) return;
    const Mat3 R_fix = Eigen::Quaterniond::FromTwoVectors(up, Vec3::UnitZ()).toRotationMatrix();
    log::info(name_, ": the start attitude is ", radToDeg(tilt), " deg off the resting accelerometer: re-levelled");
    InitialState s = start_;
    s.t_ns = t_ns;
    s.T_w_b = makeSE3(R_fix * start_.T_w_b.linear(), start_.T_w_b.translation());
    FusedPoseEstimator::initialize(s);
  }

  const char* name_;
  OrbSlam slam_;
  SE3 T_b_cl_;
  SE3 T_b_imu_;
  double gravity_;
  TimeNs level_window_ns_;
  double level_tolerance_rad_;
  InitialState start_;
  bool levelled_ = true;
  Vec3 accel_sum_ = Vec3::Zero(), gyro_sum_ = Vec3::Zero();
  std::int64_t samples_ = 0;
  TimeNs first_imu_ns_ = -1;
  int lost_after_;
  int failures_ = 0;
  std::int64_t failed_frames_ = 0;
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
