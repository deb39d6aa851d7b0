#pragma once
/// \file From a trajectory spec and a speed to the desired trajectory, in the world frame.
#include <filesystem>
#include <string>
#include <vector>

#include "clbench/control/controller_params.hpp"
#include "clbench/control/path.hpp"
#include "clbench/control/reference.hpp"
#include "clbench/control/top_view_plot.hpp"
#include "clbench/control/trajectory_spec.hpp"

namespace clb::control {

/// The start pose T_w_s of the spec's start frame in the world (yaw from degrees).
Pose2 startPoseWorld(const TrajectorySpec& spec);

/// The spec's waypoints mapped from the start frame into the world (yaw in radians).
std::vector<Waypoint> worldWaypoints(const TrajectorySpec& spec);

/// The path, the speed along it and the feasible reference the robot is to follow.
struct DesiredTrajectory {
  HermitePath path;               ///< the spline through the waypoints, world frame
  double speed;                   ///< m/s, carrot speed along the path
  ReferenceTrajectory reference;  ///< the desired trajectory, world frame
};

/// Builds the spline in the world and integrates the near-identity generator from the
/// start pose, at rest, from `t0_ns`. Throws InvalidArgument for a bad spec or speed.
DesiredTrajectory makeDesiredTrajectory(const TrajectorySpec& spec, double speed,
                                        const ControllerParams& params, TimeNs t0_ns = 0);

/// A plot from above of the waypoints (with headings), the spline and the reference path.
TopViewPlot topView(const DesiredTrajectory& desired, std::string title);

/// Loads a trajectory spec: `name_or_path` is a path (contains '/' or ends in .yaml) or
/// the name of `<config root>/trajectories/<name>.yaml`. Throws ConfigError.
TrajectorySpec loadTrajectorySpec(const std::string& name_or_path,
                                  const std::filesystem::path& config_root = {});

/// Loads controller parameters the same way, from `<config root>/controllers/`.
ControllerParams loadControllerParams(const std::string& name_or_path,
                                      const std::filesystem::path& config_root = {});

}  // namespace clb::control
