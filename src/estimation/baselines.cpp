#include "clbench/estimation/baselines.hpp"

#include <cmath>

#include "clbench/core/error.hpp"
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

namespace {
FusionParams withImuNoise(FusionParams p, const EstimatorContext& context) {
  p.imu = imuNoiseOf(context);
  return p;
}
}  // namespace

ImuNoise imuNoiseOf(const EstimatorContext& context) {
  return ImuNoise::of(context.imu != nullptr ? *context.imu : sensors::ImuParams{},
                      context.gravity);
}

FusedPoseEstimator::FusedPoseEstimator(const EstimatorContext& context, bool gyro_reference)
    : filter_(withImuNoise(context.params->fusion, context)),
      imu_noise_(imuNoiseOf(context)),
      T_b_imu_(context.T_b_imu) {
  if (gyro_reference) gyro_.emplace();
}

void FusedPoseEstimator::initialize(const InitialState& s) {
  filter_.initialize(s.t_ns, s.T_w_b * T_b_imu_, s.v_w, s.gyro_bias);
  if (gyro_) gyro_->initialize(s.t_ns, (s.T_w_b * T_b_imu_).linear(), s.gyro_bias);
  status_ = EstimatorStatus::kTracking;
}

void FusedPoseEstimator::addImu(const sensors::ImuSample& m) {
  if (m.t_ns > filter_.state().t_ns) filter_.addImu(m.t_ns, m.gyro, m.accel);
  if (gyro_) gyro_->addGyro(m.t_ns, m.gyro);
}

std::optional<FusedPoseEstimator::GyroReference> FusedPoseEstimator::gyroReference(
    TimeNs t_ns) const {
  if (!gyro_) return std::nullopt;
  return GyroReference{gyro_->at(t_ns) * T_b_imu_.linear().transpose(),
                       gyro_->sigmaRad(t_ns, imu_noise_)};
}

VisualResult FusedPoseEstimator::processFrame(const StereoFrame& f, ReadyMark& mark) {
  VisualResult r;
  r.frame = f.index;
  r.capture_ns = f.t_ns;
  measured_status_ = EstimatorStatus::kTracking;
  measured_at_rest_ = false;
  measured_correction_.reset();
  if (const auto T = measure(f, mark)) {
    r.has_pose = true;
    r.T_w_b = *T;
  }
  r.status = measured_status_;
  r.at_rest = measured_at_rest_;
  r.world_correction = measured_correction_;
  if (measured_correction_) undelivered_corrections_.push_back(*measured_correction_);
  return r;
}

SE3 FusedPoseEstimator::predictedPose(TimeNs t_ns) const {
  // the filter's state is in the world frame of the results delivered so far
  SE3 T_w_b = filter_.stateAt(t_ns).T_w_b() * T_b_imu_.inverse();
  for (const SE3& T : undelivered_corrections_) T_w_b = T * T_w_b;
  return T_w_b;
}

void FusedPoseEstimator::deliver(const VisualResult& r) {
  if (status_ != EstimatorStatus::kDiverged) status_ = r.status;
  if (r.has_pose) filter_.addPose(r.capture_ns, r.T_w_b * T_b_imu_);
  if (r.at_rest) filter_.addZeroVelocity(r.capture_ns);
  if (r.world_correction) {
    filter_.applyWorldCorrection(*r.world_correction);
    CLB_CHECK(!undelivered_corrections_.empty(),
              "a world correction delivered that was never reported");
    undelivered_corrections_.pop_front();
  }
  if (status_ != EstimatorStatus::kDiverged) status_ = r.status;
  const FusionState& s = filter_.state();
  if (!s.p_w.allFinite() || !s.q_w_b.coeffs().allFinite()) status_ = EstimatorStatus::kDiverged;
}

std::optional<Estimate> FusedPoseEstimator::estimate(TimeNs t_ns) const {
  const FusionState s = filter_.predict(t_ns);
  return Estimate{t_ns, s.T_w_b() * T_b_imu_.inverse(), s.v_w};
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
