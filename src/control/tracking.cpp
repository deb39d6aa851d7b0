#include "clbench/control/tracking.hpp"

#include <algorithm>

namespace clb::control {

VelocityCommand trackingCommand(const Pose2& T_w_b, const ReferenceState& desired,
                                const TrackingParams& params) {
  const Pose2 error = T_w_b.inverse() * desired.T_w_b;  // g^-1 g*, wrapped heading
  VelocityCommand cmd{params.k_x * error.x + desired.v,
                      params.k_theta * error.theta + params.k_y * error.y + desired.w};
  if (params.saturate) {
    cmd.v = std::clamp(cmd.v, -params.v_max, params.v_max);
    cmd.w = std::clamp(cmd.w, -params.w_max, params.w_max);
  }
  return cmd;
}

VelocityCommand trackingCommand(const Pose2& T_w_b, TimeNs t_ns,
                                const ReferenceTrajectory& reference,
                                const TrackingParams& params) {
  return trackingCommand(T_w_b, reference.desired(t_ns), params);
}

}  // namespace clb::control
