#pragma once
/// \file A desired trajectory as data: waypoints in the robot's start frame.
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"

namespace clb::control {

/// Waypoints (x m, y m, yaw deg) in the robot's start frame and the start pose in the
/// world. The path through them is built by the trajectory module.
struct TrajectorySpec {
  std::string name;                         ///< e.g. "s1"
  std::string description;                  ///< free text
  Vec3 start_pose_world{9.0, -5.0, 180.0};  ///< (x m, y m, yaw deg) of the start frame in the world
  std::vector<Vec3> waypoints;              ///< rows (x m, y m, yaw deg) in the start frame

  void visit(config::Visitor& v) {
    v.field("name", name, {.doc = "short name used in reports", .required = true});
    v.field("description", description, {.doc = "free text"});
    v.field("start_pose_world", start_pose_world,
            {.unit = "m, m, deg", .doc = "start frame in the world: x, y, yaw"});
    v.field("waypoints", waypoints,
            {.unit = "m, m, deg", .doc = "rows x, y, yaw in the start frame", .required = true});
    v.require(waypoints.size() >= 2, "waypoints", "needs at least 2 waypoints");
  }
};

}  // namespace clb::control
