#include "clbench/estimation/fused_pose_estimator.hpp"

#include "clbench/core/error.hpp"

namespace clb::estimation {

void visitTrackingPrior(config::Visitor& v, TrackingPrior& prior) {
  v.choice(
      "tracking_prior", prior,
      {{"motion_model", TrackingPrior::kMotionModel}, {"imu", TrackingPrior::kImu}},
      {.doc = "what tracking predicts a frame's pose from: motion_model, the constant-velocity "
              "model of the design's own poses (the published, vision-only designs); imu, the "
              "fusion filter's IMU-propagated pose (orb and gf also take its tilt and the "
              "gyro's heading as priors)"});
}

namespace {
FusionParams withImuNoise(FusionParams p, const EstimatorContext& context) {
  p.imu = imuNoiseOf(context);
  return p;
}
}  // namespace

FusedPoseEstimator::FusedPoseEstimator(const EstimatorContext& context, const FusionParams& fusion,
                                       bool gyro_reference)
    : filter_(withImuNoise(fusion, context)),
      imu_noise_(imuNoiseOf(context)),
      T_b_imu_(context.T_b_imu) {
  if (gyro_reference) gyro_.emplace();
}

void FusedPoseEstimator::initialize(const InitialState& s) {
  filter_.initialize(s.t_ns, s.T_w_b * T_b_imu_, s.v_w, s.gyro_bias);
  if (gyro_) gyro_->initialize(s.t_ns, (s.T_w_b * T_b_imu_).linear(), s.gyro_bias);
  motion_last_ = s.T_w_b;
  motion_step_.reset();
  motion_last_measured_ = false;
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
  measured_correction_.reset();
  if (const auto T = measure(f, mark)) {
    r.has_pose = true;
    r.T_w_b = *T;
    if (motion_last_measured_)
      motion_step_ = motion_last_.inverse() * *T;
    else
      motion_step_.reset();
    motion_last_ = *T;
    motion_last_measured_ = true;
  } else {
    motion_step_.reset();
    motion_last_measured_ = false;
  }
  // the pose is in the world before this frame's correction, as the filter takes it
  if (measured_correction_) motion_last_ = *measured_correction_ * motion_last_;
  r.status = measured_status_;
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

}  // namespace clb::estimation
