#pragma once
/// \file FusedPoseEstimator: the adapter every loosely coupled estimator is built on. A
/// subclass computes the base_link pose of a frame in `measure`; the adapter fuses those
/// poses with the IMU in the fusion filter (fusion_filter.hpp) and answers `estimate`
/// from the filter, so a new design needs only its visual pipeline
/// (docs/examples/custom_estimator is one).
#include <deque>
#include <optional>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/fusion_filter.hpp"
#include "clbench/estimation/gyro_attitude.hpp"

namespace clb::estimation {

/// What the visual tracker of a loosely coupled design predicts a frame's pose from.
enum class TrackingPrior {
  /// its own poses only (motionModelPose): the published designs, whose tracking is vision
  /// only and whose poses the fusion filter fuses afterwards
  kMotionModel,
  /// the fusion filter's IMU-propagated pose (predictedPose); orb and gf also take the
  /// filter's tilt and the gyro's heading as priors
  kImu,
};

/// Declares a design's `tracking_prior` field (motion_model | imu).
void visitTrackingPrior(config::Visitor& v, TrackingPrior& prior);

/// A loosely coupled estimator: poses from the slow path fused with the IMU. The fusion
/// filter runs in the IMU frame; poses in and out are of base_link. Subclasses compute
/// the pose of a frame in `measure`.
class FusedPoseEstimator : public Estimator {
 public:
  /// `fusion`: the filter's parameters (part of the estimator's own, as `fusion`; its IMU
  /// noise comes from the context). `gyro_reference`: also integrate the gyro alone for
  /// gyroReference() (else it gives nothing and costs nothing per IMU sample).
  FusedPoseEstimator(const EstimatorContext& context, const FusionParams& fusion,
                     bool gyro_reference = false);
  void initialize(const InitialState& s) override;
  void addImu(const sensors::ImuSample& m) override;
  VisualResult processFrame(const StereoFrame& f, ReadyMark& mark) override;
  void deliver(const VisualResult& r) override;
  std::optional<Estimate> estimate(TimeNs t_ns) const override;
  EstimatorStatus status() const override { return status_; }

 protected:
  /// The base_link pose measured from frame `f`, or nullopt when there is none. An
  /// estimator that does work after its pose is final calls `mark.ready()` once it is.
  virtual std::optional<SE3> measure(const StereoFrame& f, ReadyMark& mark) = 0;
  /// The filter's base_link pose at `t_ns` from the IMU and the poses delivered so far
  /// (during `measure`: the IMU up to the call's start), a motion prediction for frame k.
  SE3 predictedPose(TimeNs t_ns) const;
  /// The constant-velocity motion model of the poses `measure` returned, as ORB-SLAM2's
  /// and SVO's trackers predict: the last pose moved by the motion between the last two,
  /// once per processed frame whatever the time between them (the motion is forgotten
  /// after a frame without a pose; the initial pose before the first). Reads nothing of
  /// the filter or the IMU; moves with reported world corrections.
  SE3 motionModelPose() const { return motion_step_ ? motion_last_ * *motion_step_ : motion_last_; }
  /// Sets the status this frame's result carries (tracking unless called during `measure`);
  /// the estimator's status() takes it on delivery.
  void reportStatus(EstimatorStatus s) { measured_status_ = s; }
  /// Says that this frame's processing moved the estimate's world frame, new =
  /// T_new_old * old (a loop closure corrected the map): on delivery the filter's state
  /// moves with it, and until then predictedPose() applies it already.
  void reportWorldCorrection(const SE3& T_new_old) { measured_correction_ = T_new_old; }
  /// base_link's orientation at `t_ns` from the gyro alone since the start, and its std dev
  /// (rad): a heading that does not drift with the map or move with world corrections.
  /// Nothing unless constructed with `gyro_reference`.
  struct GyroReference {
    Mat3 R_w_b = Mat3::Identity();
    double sigma_rad = 0.0;
  };
  std::optional<GyroReference> gyroReference(TimeNs t_ns) const;

 private:
  FusionFilter filter_;
  std::optional<GyroAttitude> gyro_;  ///< with gyro_reference only
  ImuNoise imu_noise_;
  SE3 T_b_imu_;
  EstimatorStatus status_ = EstimatorStatus::kInitializing;
  EstimatorStatus measured_status_ = EstimatorStatus::kTracking;
  std::optional<SE3> measured_correction_;
  std::deque<SE3> undelivered_corrections_;  ///< reported, not yet delivered, oldest first
  SE3 motion_last_ = SE3::Identity();        ///< the last measured pose (or the initial one)
  std::optional<SE3> motion_step_;  ///< the motion between the last two, when both measured
  bool motion_last_measured_ = false;
};

}  // namespace clb::estimation
