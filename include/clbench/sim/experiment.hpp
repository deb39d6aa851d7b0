#pragma once
/// \file The experiment: everything that defines one episode, composed from parts.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "clbench/config/config.hpp"
#include "clbench/control/controller_params.hpp"
#include "clbench/control/trajectory_spec.hpp"
#include "clbench/dynamics/robot_params.hpp"
#include "clbench/estimation/estimator_params.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/imu_params.hpp"
#include "clbench/sim/latency.hpp"
#include "clbench/world/world_spec.hpp"

namespace clb::sim {

/// Who the controller listens to.
enum class LoopMode {
  kClosed,  ///< the controller is fed the estimator's output
  kOpen,    ///< the controller is fed the truth; the estimator runs alongside and is scored
};

/// What the closed-loop controller steers on while the estimator is not tracking (lost, or
/// initializing again after a loss). Open-loop and dataset runs steer on nothing the
/// estimator gives, so for them both values are the same.
enum class LossPolicy {
  /// The paper's behaviour (MSF kept propagating the IMU): steer on the estimator's own
  /// estimate while it offers a finite one and is not diverged (the fusion filter's
  /// IMU-propagated state, MSCKF's IMU propagation); a loss longer than
  /// `failure.max_dead_reckon_s` ends the episode as a navigation failure. An estimator
  /// with no estimate while lost stops the robot, as `kStop` does.
  kDeadReckon,
  kStop,  ///< the robot stops (zero command) until the estimator tracks again
};

/// One episode's full configuration. Parts are composed by name from `configs/` or by path.
/// When an episode counts as failed (it still writes its results).
struct FailureParams {
  double track_loss_threshold = 0.4;   ///< track-loss ratio at or above which the run is lost
  double max_tracking_rmse_m = 10.0;   ///< m, navigation failure above this tracking RMSE
  double max_estimate_error_m = 50.0;  ///< m, an estimate this far from the truth has diverged
  double world_radius_m = 30.0;  ///< m, the robot farther than this from the origin left the world
  /// s, with `on_loss: dead_reckon`: a loss longer than this ends the episode as a navigation
  /// failure. 20 s: inertial dead reckoning with the paper's low-end IMU (mpu6000) drifts by
  /// max_tracking_rmse_m = 10 m (1 sigma per horizontal axis) in about 19 s from its noise
  /// densities alone (the random-walking tilt leaks gravity, g * sigma_g * t^2.5 / sqrt(20),
  /// plus the integrated accelerometer noise); the ADIS16448 takes about 42 s.
  double max_dead_reckon_s = 20.0;
  /// m, a run whose robot ends farther than this from the desired path's end is flagged
  /// (summary `goal.reached` false, a mark in the report): not a failure, since the paper's
  /// rule is the tracking RMSE, but a run that did not arrive (issue 31)
  double goal_radius_m = 1.0;
  void visit(config::Visitor& v);
};

/// How an episode is scored beyond the fixed tracking metrics.
struct ScoringParams {
  std::string alignment = "posyaw";  ///< estimation error alignment: none, se3, posyaw, sim3
  std::vector<double> segments_m{1.0, 2.0, 5.0, 10.0};  ///< relative-error segment lengths
  void visit(config::Visitor& v);
};

/// A small study run by `clbench run`: the experiment repeated over latency delays and
/// seeds (and with delay compensation off), printed as tables. Empty: a single episode.
struct StudyParams {
  std::vector<double> delays_ms;             ///< constant latencies to run; empty: no study
  int seeds = 1;                             ///< repeats with seeds seed, seed+1, ...
  bool compare_without_compensation = true;  ///< also run with fusion delay compensation off
  void visit(config::Visitor& v);
};

struct Experiment {
  std::string name = "default";
  std::uint64_t seed = 1;  ///< master seed of every random stream of the episode
  LoopMode mode = LoopMode::kClosed;
  LossPolicy on_loss = LossPolicy::kDeadReckon;  ///< what the closed loop steers on while lost
  double speed = 1.0;                            ///< m/s, desired speed along the path
  dynamics::RobotParams robot;
  sensors::ImuParams imu;
  control::TrajectorySpec trajectory;
  control::ControllerParams controller;
  world::WorldSpec world;
  sensors::CameraParams camera;
  estimation::EstimatorParams estimator;
  LatencyParams latency;
  FailureParams failure;
  ScoringParams scoring;
  StudyParams study;

  void visit(config::Visitor& v);
};

/// Loads an experiment: `source` is the name of a file in `<config root>/experiments/` or
/// a path; `overrides` are "a.b=value". Throws ConfigError.
Experiment loadExperiment(const std::string& source, const std::vector<std::string>& overrides = {},
                          const std::filesystem::path& config_root = {});

/// Validates one config file. Its kind comes from `kind_dir` when given (e.g. "imus"),
/// else from the name of its folder; "experiments" loads a whole experiment. Throws
/// ConfigError.
void checkConfigFile(const std::filesystem::path& file, const std::string& kind_dir = {},
                     const std::filesystem::path& config_root = {});

/// The config kinds that `checkConfigFile` knows: "experiments" and every part's folder.
std::vector<std::string> configKinds();

}  // namespace clb::sim
