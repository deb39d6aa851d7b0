#include "clbench/estimation/baselines.hpp"

#include <cmath>

#include "clbench/estimation/estimator_registry.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/truth.hpp"

namespace clb::estimation {

void DelayedTruthParams::visit(config::Visitor& v) {
  v.field("fusion", fusion, {.doc = kFusionFieldDoc});
}

void SyntheticParams::visit(config::Visitor& v) {
  using config::atLeast;
  v.field("drift_percent", drift_percent,
          {.unit = "%", .doc = "position drift per distance travelled", .rule = atLeast(0)});
  v.field("yaw_drift_deg_per_m", yaw_drift_deg_per_m,
          {.unit = "deg/m", .doc = "heading drift per metre", .rule = atLeast(0)});
  v.field("noise_sigma_p", noise_sigma_p,
          {.unit = "m", .doc = "white noise on each position", .rule = atLeast(0)});
  v.field("noise_sigma_q", noise_sigma_q,
          {.unit = "rad", .doc = "white noise on each orientation axis", .rule = atLeast(0)});
  v.field("fusion", fusion, {.doc = kFusionFieldDoc});
}

namespace {

class TruthEstimator final : public Estimator, public TruthFeed {
 public:
  bool usesImages() const override { return false; }
  void initialize(const InitialState&) override {}
  void addImu(const sensors::ImuSample&) override {}
  VisualResult processFrame(const StereoFrame& f, ReadyMark&) override {
    return VisualResult{.frame = f.index,
                        .capture_ns = f.t_ns,
                        .has_pose = true,
                        .T_w_b = takeCaptureTruth(f.index)};
  }
  void deliver(const VisualResult&) override {}
  std::optional<Estimate> estimate(TimeNs t_ns) const override {
    return Estimate{t_ns, truth().poseNow(t_ns), truth().velocityNow(t_ns)};
  }
  EstimatorStatus status() const override { return EstimatorStatus::kTracking; }
};

class DelayedTruthEstimator final : public FusedPoseEstimator, public TruthFeed {
 public:
  DelayedTruthEstimator(const EstimatorContext& context, const DelayedTruthParams& params)
      : FusedPoseEstimator(context, params.fusion) {}
  bool usesImages() const override { return false; }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark&) override {
    return takeCaptureTruth(f.index);
  }
};

class SyntheticEstimator final : public FusedPoseEstimator, public TruthFeed {
 public:
  SyntheticEstimator(const EstimatorContext& context, const SyntheticParams& params)
      : FusedPoseEstimator(context, params.fusion),
        params_(params),
        rng_(context.streams.stream("estimator.synthetic")),
        drift_rng_(context.streams.stream("estimator.synthetic.drift")),
        drift_heading_(drift_rng_.uniform(-kPi, kPi)) {}
  bool usesImages() const override { return false; }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark&) override {
    const SE3 T_w_b = takeCaptureTruth(f.index);
    const Vec3 p = T_w_b.translation();
    if (last_p_) {
      // drift grows with the distance travelled, in a slowly wandering horizontal direction: a
      // random walk over fixed steps of distance from its own stream, so the drift at a distance
      // does not depend on which frames were measured (a dropped frame changes nothing)
      double d = (p - *last_p_).head<2>().norm();
      yaw_error_ += degToRad(params_.yaw_drift_deg_per_m) * d;
      while (d > 0.0) {
        const double remaining = kDriftStepM - step_travelled_;
        const double step = std::min(d, remaining);
        offset_ += 0.01 * params_.drift_percent * step *
                   Vec3(std::cos(drift_heading_), std::sin(drift_heading_), 0.0);
        d -= step;
        if (step < remaining) {
          step_travelled_ += step;
        } else {
          drift_heading_ += 0.2 * std::sqrt(kDriftStepM) * drift_rng_.gaussian();
          step_travelled_ = 0.0;
        }
      }
    }
    last_p_ = p;
    const Vec3 noise_p(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    const Vec3 noise_q(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    const Mat3 R =
        rotationFromYaw(yaw_error_) * T_w_b.linear() * expSO3(params_.noise_sigma_q * noise_q);
    return makeSE3(R, p + offset_ + params_.noise_sigma_p * noise_p);
  }

 private:
  static constexpr double kDriftStepM = 0.05;  ///< m, distance between drift direction changes
  SyntheticParams params_;
  Rng rng_;        ///< the white noise of each measurement
  Rng drift_rng_;  ///< the drift direction's random walk
  double drift_heading_;
  double step_travelled_ = 0.0;  ///< m, distance travelled in the current drift step
  Vec3 offset_ = Vec3::Zero();
  double yaw_error_ = 0.0;
  std::optional<Vec3> last_p_;
};

std::unique_ptr<Estimator> makeTruthEstimator(const EstimatorContext&) {
  return std::make_unique<TruthEstimator>();
}
std::unique_ptr<Estimator> makeDelayedTruthEstimator(const EstimatorContext& context,
                                                     const DelayedTruthParams& params) {
  return std::make_unique<DelayedTruthEstimator>(context, params);
}
std::unique_ptr<Estimator> makeSyntheticEstimator(const EstimatorContext& context,
                                                  const SyntheticParams& params) {
  return std::make_unique<SyntheticEstimator>(context, params);
}

const EstimatorRegistration kTruth("truth", "the true state, no delay (baseline)",
                                   makeTruthEstimator);
const EstimatorRegistration kDelayedTruth(
    "delayed_truth",
    "the true pose of each frame through the latency model and the fusion "
    "filter (baseline)",
    makeDelayedTruthEstimator);
const EstimatorRegistration kSynthetic(
    "synthetic",
    "the true pose with drift and noise, through the latency model and the fusion "
    "filter (baseline)",
    makeSyntheticEstimator);

}  // namespace

}  // namespace clb::estimation
