#pragma once
/// \file Time-stamped poses and their interpolation.
#include <optional>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"

namespace clb {

/// A pose T_w_b (body to world) at a time.
struct StampedPose {
  TimeNs t_ns = 0;
  SE3 T_w_b = SE3::Identity();
};

/// Poses in non-decreasing time order.
using Trajectory = std::vector<StampedPose>;

/// The pose at `t_ns`, interpolated (slerp and linear) between the neighbouring samples;
/// nullopt outside [front, back] or for an empty trajectory.
std::optional<SE3> interpolatePose(const Trajectory& trajectory, TimeNs t_ns);

/// Index of the sample nearest in time to `t_ns` within `max_dt_ns`; nullopt when none.
std::optional<std::size_t> nearestSample(const Trajectory& trajectory, TimeNs t_ns,
                                         TimeNs max_dt_ns);

}  // namespace clb
