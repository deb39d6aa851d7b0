#include "clbench/estimation/baselines.hpp"

#include <cmath>

#include "clbench/core/error.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/direct/direct_estimator.hpp"
#include "clbench/estimation/msckf/msckf_estimator.hpp"
#include "clbench/estimation/orb/orb_estimator.hpp"
#include "clbench/estimation/sliding_window/sliding_window.hpp"

namespace clb::estimation {

std::string_view statusName(EstimatorStatus s) {
  switch (s) {
    case EstimatorStatus::kInitializing:
      return "initializing";
    case EstimatorStatus::kTracking:
      return "tracking";
    case EstimatorStatus::kLost:
      return "lost";
    case EstimatorStatus::kDiverged:
      return "diverged";
  }
  return "?";
}

ImuNoise imuNoiseOf(const EstimatorContext& context) {
  return ImuNoise::of(context.imu != nullptr ? *context.imu : sensors::ImuParams{},
                      context.gravity);
}

namespace {

class TruthEstimator final : public Estimator {
 public:
  bool usesImages() const override { return false; }
  bool usesTruth() const override { return true; }
  void initialize(const InitialState& s) override {
    CLB_CHECK(s.truth != nullptr, "the truth estimator needs a truth source");
    truth_ = s.truth;
  }
  void addImu(const sensors::ImuSample&) override {}
  VisualResult processFrame(const StereoFrame& f, ReadyMark&) override {
    return VisualResult{
        .frame = f.index, .capture_ns = f.t_ns, .has_pose = true, .T_w_b = f.truth_T_w_b};
  }
  void deliver(const VisualResult&) override {}
  std::optional<Estimate> estimate(TimeNs t_ns) const override {
    return Estimate{t_ns, truth_->poseNow(t_ns), truth_->velocityNow(t_ns)};
  }
  EstimatorStatus status() const override { return EstimatorStatus::kTracking; }

 private:
  const TruthSource* truth_ = nullptr;
};

class DelayedTruthEstimator final : public FusedPoseEstimator {
 public:
  using FusedPoseEstimator::FusedPoseEstimator;
  bool usesImages() const override { return false; }
  bool usesTruth() const override { return true; }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark&) override { return f.truth_T_w_b; }
};

class SyntheticEstimator final : public FusedPoseEstimator {
 public:
  explicit SyntheticEstimator(const EstimatorContext& context)
      : FusedPoseEstimator(context),
        params_(context.params->synthetic),
        rng_(context.streams.stream("estimator.synthetic")),
        drift_heading_(rng_.uniform(-kPi, kPi)) {}
  bool usesImages() const override { return false; }
  bool usesTruth() const override { return true; }

 protected:
  std::optional<SE3> measure(const StereoFrame& f, ReadyMark&) override {
    const Vec3 p = f.truth_T_w_b.translation();
    if (last_p_) {
      // drift grows with the distance travelled, in a slowly wandering horizontal direction
      const double d = (p - *last_p_).head<2>().norm();
      drift_heading_ += 0.2 * std::sqrt(std::max(d, 0.0)) * rng_.gaussian();
      offset_ += 0.01 * params_.drift_percent * d *
                 Vec3(std::cos(drift_heading_), std::sin(drift_heading_), 0.0);
      yaw_error_ += degToRad(params_.yaw_drift_deg_per_m) * d;
    }
    last_p_ = p;
    const Vec3 noise_p(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    const Vec3 noise_q(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    const Mat3 R = rotationFromYaw(yaw_error_) * f.truth_T_w_b.linear() *
                   expSO3(params_.noise_sigma_q * noise_q);
    return makeSE3(R, p + offset_ + params_.noise_sigma_p * noise_p);
  }

 private:
  SyntheticParams params_;
  Rng rng_;
  double drift_heading_;
  Vec3 offset_ = Vec3::Zero();
  double yaw_error_ = 0.0;
  std::optional<Vec3> last_p_;
};

}  // namespace

std::unique_ptr<Estimator> makeTruthEstimator(const EstimatorContext&) {
  return std::make_unique<TruthEstimator>();
}
std::unique_ptr<Estimator> makeDelayedTruthEstimator(const EstimatorContext& context) {
  return std::make_unique<DelayedTruthEstimator>(context);
}
std::unique_ptr<Estimator> makeSyntheticEstimator(const EstimatorContext& context) {
  return std::make_unique<SyntheticEstimator>(context);
}

EstimatorRegistry::EstimatorRegistry() {
  add("truth", makeTruthEstimator);
  add("delayed_truth", makeDelayedTruthEstimator);
  add("synthetic", makeSyntheticEstimator);
  add("sliding_window", sliding_window::makeSlidingWindowEstimator);
  add("orb", orb::makeOrbEstimator);
  add("gf", orb::makeGfEstimator);
  add("msckf", msckf::makeMsckfEstimator);
  add("direct", direct::makeDirectEstimator);
}

EstimatorRegistry& EstimatorRegistry::instance() {
  static EstimatorRegistry registry;
  return registry;
}

void EstimatorRegistry::add(const std::string& id, EstimatorFactory factory) {
  if (!factories_.emplace(id, std::move(factory)).second) {
    throw InvalidArgument("estimator id '" + id + "' is already registered");
  }
}

std::vector<std::string> EstimatorRegistry::ids() const {
  std::vector<std::string> out;
  for (const auto& [id, f] : factories_) out.push_back(id);
  return out;
}

std::unique_ptr<Estimator> EstimatorRegistry::create(const std::string& id,
                                                     const EstimatorContext& context) const {
  const auto it = factories_.find(id);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& k : ids()) known += (known.empty() ? "" : ", ") + k;
    throw InvalidArgument("unknown estimator '" + id + "'; known: " + known);
  }
  return it->second(context);
}

}  // namespace clb::estimation
