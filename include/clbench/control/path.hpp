#pragma once
/// \file The desired path: a cubic Hermite spline through waypoints, arc-length parameterized.
#include <vector>

#include "clbench/core/geometry.hpp"

namespace clb::control {

/// One waypoint of a path: position (m) and heading (rad), all in one frame.
struct Waypoint {
  Vec2 p;
  double yaw = 0.0;
};

/// A planar cubic Hermite spline through waypoints, in the frame of the waypoints.
///
/// The spline parameter u in [0, 1] is the normalised cumulative chord length of the
/// waypoint polyline (u_i = chord length up to waypoint i / L, L the polyline's total
/// length). At waypoint i the tangent is dP/du = L (cos yaw_i, sin yaw_i); on segment i
/// with local parameter tau in [0, 1] (du_i = u_{i+1} - u_i) the Hermite basis uses the
/// tangents scaled by du_i, i.e. m = chord_i (cos yaw, sin yaw).
///
/// Arc length s in [0, length()] is computed numerically: a table of the spline sampled
/// at `samples_per_metre` points per metre of polyline length, accumulated chord by
/// chord; a point at arc length s maps back to u by linear interpolation in that table.
class HermitePath {
 public:
  /// Preconditions (throw InvalidArgument): at least two waypoints, no two consecutive
  /// waypoints at the same position, `samples_per_metre` > 0.
  HermitePath(std::vector<Waypoint> waypoints, double samples_per_metre);

  /// Arc length of the spline (m), from the table.
  double length() const { return arc_.back(); }
  /// Total length of the waypoint polyline (m).
  double polylineLength() const { return polyline_length_; }
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }

  /// Spline point at parameter u (clamped to [0, 1]).
  Vec2 pointAtU(double u) const;
  /// dP/du at parameter u (clamped to [0, 1]).
  Vec2 derivativeAtU(double u) const;
  /// Parameter u at arc length s (clamped to [0, length()]).
  double uAtArcLength(double s) const;
  /// Spline point at arc length s (clamped).
  Vec2 point(double s) const { return pointAtU(uAtArcLength(s)); }
  /// Unit tangent at arc length s (clamped); the waypoint heading where dP/du vanishes.
  Vec2 unitTangent(double s) const;

  /// The spline sampled at arc-length spacing of about `step` m (> 0), both ends included.
  std::vector<Vec2> sample(double step) const;

 private:
  // the segment index and local parameter tau in [0, 1] of parameter u
  void locate(double u, std::size_t& segment, double& tau) const;

  std::vector<Waypoint> waypoints_;
  std::vector<double> knots_;  // u_i, knots_.front() = 0, knots_.back() = 1
  double polyline_length_ = 0.0;
  std::vector<double> table_u_;  // arc-length table: u values, uniform in u
  std::vector<double> arc_;      // cumulative arc length at table_u_
};

}  // namespace clb::control
