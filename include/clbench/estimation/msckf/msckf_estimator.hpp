#pragma once
/// \file The `msckf` estimator: our implementation of the MSCKF design (Mourikis &
/// Roumeliotis 2007; stereo as in Sun et al. 2018), tightly coupled, on the Estimator
/// interface directly.
///
/// Slow path (processFrame, timed): the filter is propagated with the IMU samples up to the
/// frame's capture (the last reading extrapolated over the rest of the interval), the front
/// end tracks the features (told the gyro's rotation since the previous frame), and the
/// filter clones and updates. The result carries the updated IMU state at capture.
/// Fast path: `deliver` adopts that state and propagates it through the IMU samples received
/// since the capture; `addImu` propagates it by each new sample, and `estimate` extrapolates it
/// to the asked time with the latest reading. So a visual update reaches the output only when
/// it is delivered: the latency of the update is the latency of the estimate's correction.
/// Poses in and out are of base_link; the filter runs in the IMU frame.
///
/// Status: tracking; lost while no frame's update has used a feature track for `lost_after_s`
/// (the output goes on as IMU dead reckoning, and tracking resumes with the next accepted
/// update); diverged, for good, when the filter's state or covariance is no longer finite.
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/msckf/filter.hpp"

namespace clb::estimation::msckf {

/// Tracks features in one frame: normalized coordinates with stable ids. `R_cprev_ccur` is
/// the predicted rotation of the left camera since the previous frame (from the gyro).
using FrontEnd = std::function<std::vector<FeatureMeasurement>(const StereoFrame& frame,
                                                               const Mat3& R_cprev_ccur)>;

class MsckfEstimator final : public Estimator {
 public:
  /// `uses_images`: whether `front_end` reads the frames' images.
  MsckfEstimator(const EstimatorContext& context, const MsckfParams& params, FrontEnd front_end,
                 bool uses_images);
  /// Logs the mean thread CPU time per frame of the front end and of the filter update.
  ~MsckfEstimator() override;
  MsckfEstimator(const MsckfEstimator&) = delete;
  MsckfEstimator& operator=(const MsckfEstimator&) = delete;

  bool usesImages() const override { return uses_images_; }
  void initialize(const InitialState& s) override;
  void addImu(const sensors::ImuSample& m) override;
  VisualResult processFrame(const StereoFrame& f, ReadyMark& mark) override;
  void deliver(const VisualResult& r) override;
  std::optional<Estimate> estimate(TimeNs t_ns) const override;
  EstimatorStatus status() const override { return status_; }

  /// The slow path's filter (tests).
  const MsckfFilter& filter() const { return filter_; }
  /// The last frame's update (tests, logs).
  const UpdateStats& lastUpdate() const { return last_update_; }

 private:
  void trimImu();

  FrontEnd front_end_;
  bool uses_images_;
  double gravity_;
  SE3 T_b_imu_;
  Mat3 R_i_cl_;
  MsckfFilter filter_;
  // slow path
  sensors::ImuSample slow_reading_;  // the last sample the filter was propagated with
  std::optional<Mat3> last_frame_R_w_i_;
  TimeNs lost_after_ns_;
  TimeNs last_accepted_ns_ = 0;  // capture of the last frame whose update used a track
  UpdateStats last_update_;
  struct StageTimes {
    TimeNs front_end_ns = 0, filter_ns = 0;  // thread CPU time (logs only)
    std::int64_t frames = 0;
  } times_;
  // fast path
  std::deque<sensors::ImuSample> imu_;  // samples after min(delivered capture, filter time)
  ImuState delivered_;                  // the last delivered state, at its capture
  ImuState fast_;                       // delivered_ propagated to the latest sample
  sensors::ImuSample last_reading_;
  EstimatorStatus status_ = EstimatorStatus::kInitializing;
};

/// The registry's `msckf`: the filter behind the shared stereo KLT front end (estimation/klt),
/// its RANSAC drawing from the episode's stream "estimator.msckf.klt".
std::unique_ptr<Estimator> makeMsckfEstimator(const EstimatorContext& context,
                                              const MsckfParams& params);

}  // namespace clb::estimation::msckf
