#pragma once
/// \file The estimator interface, its inputs and outputs, and the registry by id.
///
/// The scheduler drives an estimator on two paths (DESIGN.md, "Latency"):
/// - fast path: `addImu` for every IMU sample, `deliver` when a visual result's delivery
///   time f_k is reached, `estimate` whenever the controller asks (high rate);
/// - slow path: `processFrame` for each frame the visual pipeline starts, timed by the
///   latency model. Its result must not change what `estimate` returns until `deliver`.
/// `processFrame` is only given IMU samples stamped at or before its start time.
/// Expected outcomes (initializing, lost, diverged) are values, never exceptions.
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/estimator_params.hpp"
#include "clbench/estimation/imu_noise.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"
#include "clbench/sensors/imu.hpp"

namespace clb::estimation {

/// Where an estimator stands.
enum class EstimatorStatus { kInitializing, kTracking, kLost, kDiverged };
std::string_view statusName(EstimatorStatus s);

/// How the robot moves before the trajectory starts.
enum class StartMotion {
  kStatic,  ///< at rest (10 s by default)
  kCircle,  ///< a circle at v = w = pi/5, as the reference did for VINS-style estimators
};

/// The true state of base_link, for the baselines only (`truth`, `delayed_truth`,
/// `synthetic`); estimators of real designs must not use it.
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  /// T_w_b and v_w of base_link at `t_ns`, which must be the current simulated time.
  virtual SE3 poseNow(TimeNs t_ns) const = 0;
  virtual Vec3 velocityNow(TimeNs t_ns) const = 0;
};

/// What an estimator is told at the start of an episode.
struct InitialState {
  TimeNs t_ns = 0;
  SE3 T_w_b = SE3::Identity();  ///< base_link in the world at t_ns
  Vec3 v_w = Vec3::Zero();
  /// rad/s, IMU frame: the gyro bias when the start measured it (a dataset's resting
  /// start: the mean rate at rest), else zero
  Vec3 gyro_bias = Vec3::Zero();
  const TruthSource* truth = nullptr;  ///< baselines only
};

/// One stereo capture. Images are empty when the estimator does not use them.
struct StereoFrame {
  std::int64_t index = 0;
  TimeNs t_ns = 0;  ///< capture time
  std::shared_ptr<const sensors::StereoImages> images;
  SE3 truth_T_w_b = SE3::Identity();  ///< true base_link pose at capture: baselines only
};

/// The outcome of one processFrame call, delivered at f_k.
struct VisualResult {
  std::int64_t frame = 0;
  TimeNs capture_ns = 0;
  bool has_pose = false;
  SE3 T_w_b = SE3::Identity();  ///< base_link pose at capture, when has_pose
  bool at_rest = false;  ///< the frame shows the camera at rest (a zero-velocity measurement)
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

/// Lets an estimator say "the pose is ready" before its processFrame call returns; the
/// latency model then times delivery to this mark, while the resource stays busy until
/// the call ends.
class ReadyMark {
 public:
  virtual ~ReadyMark() = default;
  virtual void ready() = 0;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual bool usesImages() const = 0;
  /// True for estimators that read InitialState::truth or StereoFrame::truth_T_w_b (the
  /// baselines); they cannot run on recorded data without ground truth.
  virtual bool usesTruth() const { return false; }
  virtual StartMotion startMotion() const { return StartMotion::kStatic; }
  virtual void initialize(const InitialState& s) = 0;
  virtual void addImu(const sensors::ImuSample& m) = 0;
  virtual VisualResult processFrame(const StereoFrame& f, ReadyMark& mark) = 0;
  virtual void deliver(const VisualResult& r) = 0;
  /// The estimate for the controller at `t_ns` (the current time); nullopt while there is none.
  virtual std::optional<Estimate> estimate(TimeNs t_ns) const = 0;
  virtual EstimatorStatus status() const = 0;
};

/// What a factory gets to build an estimator.
struct EstimatorContext {
  const EstimatorParams* params = nullptr;
  const sensors::ImuParams* imu = nullptr;
  const sensors::CameraParams* camera = nullptr;
  SE3 T_b_imu = SE3::Identity();  ///< IMU mount in base_link
  SE3 T_b_cl = SE3::Identity();   ///< left camera mount in base_link
  SE3 T_b_cr = SE3::Identity();   ///< right camera mount in base_link
  double gravity = 9.8;           ///< m/s^2
  RandomStreams streams{0};       ///< the episode's streams (draw under "estimator.*")
};

/// The noise densities of the context's IMU part and its gravity (the IMU part's defaults,
/// sensors::ImuParams, when the context has none).
ImuNoise imuNoiseOf(const EstimatorContext& context);

using EstimatorFactory = std::function<std::unique_ptr<Estimator>(const EstimatorContext&)>;

/// Estimators by id. The built-in ones are registered on first use; a program that links
/// libclbench adds its own with `add` before running an episode.
class EstimatorRegistry {
 public:
  static EstimatorRegistry& instance();
  /// Throws InvalidArgument when `id` is taken.
  void add(const std::string& id, EstimatorFactory factory);
  bool contains(const std::string& id) const { return factories_.count(id) > 0; }
  /// Throws InvalidArgument naming the known ids when `id` is unknown.
  std::unique_ptr<Estimator> create(const std::string& id, const EstimatorContext& context) const;
  std::vector<std::string> ids() const;

 private:
  EstimatorRegistry();
  std::map<std::string, EstimatorFactory> factories_;
};

}  // namespace clb::estimation
