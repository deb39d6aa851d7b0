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
#include "clbench/render/camera.hpp"
#include "clbench/sensors/imu_params.hpp"
#include "clbench/world/world_spec.hpp"

namespace clb::sim {

/// Who the controller listens to.
enum class LoopMode {
  kClosed,  ///< the controller is fed the estimator's output
  kOpen,    ///< the controller is fed the truth; the estimator runs alongside and is scored
};

/// One episode's full configuration. Parts are composed by name from `configs/` or by path.
struct Experiment {
  std::string name = "default";
  std::uint64_t seed = 1;  ///< master seed of every random stream of the episode
  LoopMode mode = LoopMode::kClosed;
  double speed = 1.0;  ///< m/s, desired speed along the path
  dynamics::RobotParams robot;
  sensors::ImuParams imu;
  control::TrajectorySpec trajectory;
  control::ControllerParams controller;
  world::WorldSpec world;
  render::CameraParams camera;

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
