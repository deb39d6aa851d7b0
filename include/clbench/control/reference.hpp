#pragma once
/// \file The desired trajectory over time: a feasible reference of poses and velocities.
#include <string>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"

namespace clb::control {

/// One reference state: the planar pose T_w_b of base_link in the world and its body
/// velocities (forward v in m/s, yaw rate w in rad/s).
struct ReferenceState {
  TimeNs t_ns = 0;
  Pose2 T_w_b;
  double v = 0.0;
  double w = 0.0;
};

/// How the generation of a reference went.
struct ReferenceSummary {
  TimeNs carrot_end_ns = 0;          ///< when the carrot reached the end of the path
  bool converged = false;            ///< the reference ended because the robot arrived and stopped
                                     ///< (false: it ended at the time limit)
  double max_carrot_distance = 0.0;  ///< m, largest distance from the carrot to the virtual point
};

/// A reference sampled at a fixed rate, t_k = t0 + k * period (exact integer times).
class ReferenceTrajectory {
 public:
  /// `samples` at the times of `RateSchedule(rate_hz, samples.front().t_ns)`; at least one.
  ReferenceTrajectory(std::vector<ReferenceState> samples, double rate_hz,
                      const ReferenceSummary& summary);

  /// The desired state at `t_ns`: linear interpolation of position, velocities and
  /// (shortest-way) heading between the neighbouring samples. Before the start: the first
  /// pose at rest; after the end: the last pose at rest (v = w = 0).
  ReferenceState desired(TimeNs t_ns) const;

  TimeNs startTime() const { return samples_.front().t_ns; }
  TimeNs endTime() const { return samples_.back().t_ns; }
  const ReferenceSummary& summary() const { return summary_; }
  double rateHz() const { return schedule_.rateHz(); }
  const std::vector<ReferenceState>& samples() const { return samples_; }

  /// Length (m) of the reference path: sum of the distances between samples.
  double pathLength() const;

 private:
  std::vector<ReferenceState> samples_;
  RateSchedule schedule_;  // sample times
  ReferenceSummary summary_;
};

/// The samples as TUM text, one line per sample: `t x y z qx qy qz qw` with t in seconds
/// (exact to the nanosecond), world coordinates, z = 0 and the heading as a quaternion.
std::string formatTum(const ReferenceTrajectory& reference);

}  // namespace clb::control
