#pragma once
/// \file The floor plan seen from above, and the waypoint polylines drawn on it.
#include <string>
#include <vector>

#include "clbench/control/trajectory_spec.hpp"
#include "clbench/core/geometry.hpp"
#include "clbench/world/world.hpp"

namespace clb::world {

/// The waypoints of `spec` mapped to the world frame by `spec.start_pose_world`
/// (x m, y m, yaw deg): p_w = T_w_start * p_start. Returns (x, y) in metres.
std::vector<Vec2> waypointPolylineWorld(const control::TrajectorySpec& spec);

/// Poses every `step_m` metres along a polyline (linear between its points, yaw facing
/// along the current segment), starting at its first point and ending at its last.
/// This is the straight-line stand-in for the desired path (the trajectory module builds
/// the spline); the texture check and the map use it. Precondition: step_m > 0.
std::vector<Pose2> samplePolyline(const std::vector<Vec2>& polyline, double step_m);

/// PNG bytes of the floor plan from above: every triangle that rises above the floor
/// (walls dark gray, constant-albedo props in red), a 1 m grid, the world axes at the
/// origin, and optionally a path (blue) with its start (green). `px_per_m` > 0.
std::string floorMapPng(const World& world, const std::vector<Vec2>& path_w = {},
                        double px_per_m = 20.0);

}  // namespace clb::world
