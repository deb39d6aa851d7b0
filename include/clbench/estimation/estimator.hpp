#pragma once
/// \file The estimator interface, its inputs and outputs, and the registry by id.
///
/// The scheduler drives an estimator on two paths (DESIGN.md, "Latency"):
/// - fast path: `addImu` for every IMU sample, `deliver` when a visual result's delivery
///   time f_k is reached, `estimate` whenever the controller asks (high rate);
/// - slow path: `processFrame` for each frame the visual pipeline starts, timed by the
///   latency model. Its result must not change what `estimate` returns until `deliver`;
/// - mapping resource (optional): a MappingJob `processFrame` hands over runs at its start
///   and commits at the end of its mapping span; the commit changes what later
///   `processFrame` calls see, never what `estimate` returns (a loop correction travels with
///   a later frame's result).
/// `processFrame` is only given IMU samples stamped at or before its start time.
/// Expected outcomes (initializing, lost, diverged) are values, never exceptions.
///
/// The inputs are sensor data only: no type here carries the truth, and this header
/// depends on no renderer, world or dynamics header. The baselines that need the truth
/// get it through their own channel (truth.hpp). The registry of estimators by id, each
/// with its own parameters, is in estimator_registry.hpp.
#include <any>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/imu_noise.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"
#include "clbench/sensors/imu_sample.hpp"
#include "clbench/sensors/imu_params.hpp"

namespace clb::estimation {

/// Where an estimator stands.
enum class EstimatorStatus { kInitializing, kTracking, kLost, kDiverged };
std::string_view statusName(EstimatorStatus s);

/// How the robot moves before the trajectory starts.
enum class StartMotion {
  kStatic,  ///< at rest (10 s by default)
  kCircle,  ///< a circle at v = w = pi/5, as the reference did for VINS-style estimators
};

/// What an estimator is told at the start of an episode.
struct InitialState {
  TimeNs t_ns = 0;
  SE3 T_w_b = SE3::Identity();  ///< base_link in the world at t_ns
  Vec3 v_w = Vec3::Zero();
  /// rad/s, IMU frame: the gyro bias when the start measured it (a dataset's resting
  /// start: the mean rate at rest), else zero
  Vec3 gyro_bias = Vec3::Zero();
};

/// One stereo capture. `images` is null when the estimator does not use them; its right
/// image may be made when first asked for (sensors::StereoCapture), and the time that
/// takes is not the estimator's.
struct StereoFrame {
  std::int64_t index = 0;
  TimeNs t_ns = 0;  ///< capture time
  std::shared_ptr<const sensors::StereoCapture> images;
};

/// The outcome of one processFrame call, delivered at f_k.
struct VisualResult {
  std::int64_t frame = 0;
  TimeNs capture_ns = 0;
  bool has_pose = false;
  SE3 T_w_b = SE3::Identity();  ///< base_link pose at capture, when has_pose
  /// the estimator's world frame moved while it processed the frame (a loop closure):
  /// new = world_correction * old, applied on delivery after the frame's pose (which is in
  /// the old frame)
  std::optional<SE3> world_correction;
  EstimatorStatus status = EstimatorStatus::kTracking;
  std::any extra;  ///< estimator-private payload (e.g. an optimized state)
};

/// The high-rate output.
struct Estimate {
  TimeNs t_ns = 0;  ///< the stamp the pose refers to
  SE3 T_w_b = SE3::Identity();
  Vec3 v_w = Vec3::Zero();
};

/// Work for an estimator's mapping resource (DESIGN.md, "Two resources where the design has
/// two threads"): what ORB-SLAM's local mapping and loop closing threads do after tracking
/// hands them a keyframe. The job computes in `run` on the estimator's state as it is when
/// the resource starts it, and keeps its results to itself; `commit` makes them visible to
/// tracking, at the end of the job's mapping span. The estimator that made the job must
/// outlive it; a job still running when the episode ends is never committed.
class MappingJob {
 public:
  virtual ~MappingJob() = default;
  virtual void run() = 0;
  virtual void commit() = 0;
};

/// The estimator's handle on its compute resources during one processFrame call.
///
/// `ready()` says "the pose is ready" before the call returns; the latency model then
/// times delivery to this mark, while the tracking resource stays busy until the call ends.
///
/// `startMapping` hands a job to the mapping resource (at most one per call). The
/// scheduler's mark starts it when the call has ended and the resource is free (jobs wait
/// first in, first out), and commits it after its mapping span; the frame's own spans do
/// not include it. This default, for a caller without a mapping resource, runs and commits
/// the job inside the call: one resource, as before. `mappingBusy()` says whether the
/// mapping resource has a job running or waiting at the call's start (false by default),
/// so that tracking can decline a keyframe as ORB-SLAM's does while local mapping is busy.
/// An estimator that never calls either keeps one resource.
class ReadyMark {
 public:
  virtual ~ReadyMark() = default;
  virtual void ready() = 0;
  virtual bool mappingBusy() const { return false; }
  virtual void startMapping(std::unique_ptr<MappingJob> job) {
    job->run();
    job->commit();
  }
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual bool usesImages() const = 0;
  virtual StartMotion startMotion() const { return StartMotion::kStatic; }
  virtual void initialize(const InitialState& s) = 0;
  virtual void addImu(const sensors::ImuSample& m) = 0;
  virtual VisualResult processFrame(const StereoFrame& f, ReadyMark& mark) = 0;
  virtual void deliver(const VisualResult& r) = 0;
  /// The estimate for the controller at `t_ns` (the current time); nullopt while there is none.
  virtual std::optional<Estimate> estimate(TimeNs t_ns) const = 0;
  virtual EstimatorStatus status() const = 0;
};

/// What a factory gets to build an estimator, besides its own parameters: the episode's
/// sensors, their mounts and its random streams.
struct EstimatorContext {
  const sensors::ImuParams* imu = nullptr;
  const sensors::CameraParams* camera = nullptr;
  SE3 T_b_imu = SE3::Identity();  ///< IMU mount in base_link
  SE3 T_b_cl = SE3::Identity();   ///< left camera mount in base_link
  SE3 T_b_cr = SE3::Identity();   ///< right camera mount in base_link
  double gravity = 9.8;           ///< m/s^2
  RandomStreams streams{0};       ///< the episode's streams (draw under "estimator.*")

  /// The camera part, for an estimator that uses images; a context without one is a bug
  /// of the caller (CLB_CHECK).
  const sensors::CameraParams& requireCamera() const;
};

/// The noise densities of the context's IMU part and its gravity (the IMU part's defaults,
/// sensors::ImuParams, when the context has none).
ImuNoise imuNoiseOf(const EstimatorContext& context);

}  // namespace clb::estimation
