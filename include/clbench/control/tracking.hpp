#pragma once
/// \file The tracking law (the paper's eq. 5): body-frame pose error to (v, w) commands.
#include "clbench/control/controller_params.hpp"
#include "clbench/control/reference.hpp"

namespace clb::control {

/// A velocity command for base_link: forward v (m/s) and yaw rate w (rad/s), body frame.
struct VelocityCommand {
  double v = 0.0;
  double w = 0.0;
};

/// Eq. 5: with the error g~ = g^-1 g* = (x~, y~, theta~) of the desired pose in the body
/// frame of the feedback pose `T_w_b`,
///   v = k_x x~ + v*,   w = k_theta theta~ + k_y y~ + w*,
/// then clamped to |v| <= v_max, |w| <= w_max when `params.saturate`. A pure function.
VelocityCommand trackingCommand(const Pose2& T_w_b, const ReferenceState& desired,
                                const TrackingParams& params);

/// The same with the desired state interpolated at the feedback time stamp `t_ns` (the
/// capture time of the pose, which may lie in the past for a delayed estimate).
VelocityCommand trackingCommand(const Pose2& T_w_b, TimeNs t_ns,
                                const ReferenceTrajectory& reference, const TrackingParams& params);

}  // namespace clb::control
