#pragma once
/// \file Closed-loop tracking against any plant, a kinematic unicycle plant, and the
/// tracking error (desired vs actual position, paired in time).
#include <cstddef>
#include <functional>
#include <vector>

#include "clbench/control/controller_params.hpp"
#include "clbench/control/reference.hpp"
#include "clbench/control/tracking.hpp"

namespace clb::control {

/// A planar pose T_w_b of base_link in the world at a time.
struct TimedPose2 {
  TimeNs t_ns = 0;
  Pose2 T_w_b;
};

/// A plant driven by velocity commands: holds `cmd` from `t_from_ns` to `t_to_ns` and
/// returns the true pose T_w_b at `t_to_ns`. Wraps any robot model (kinematic, ODE, ...).
using PlantStep =
    std::function<Pose2(const VelocityCommand& cmd, TimeNs t_from_ns, TimeNs t_to_ns)>;

/// What one closed-loop run recorded, at every control tick.
struct ClosedLoopRun {
  std::vector<TimedPose2> actual;         ///< true pose at each tick (the feedback)
  std::vector<VelocityCommand> commands;  ///< command sent at each tick
};

/// Runs the tracking law at `params.rate_hz` with true-pose feedback, from the reference's
/// start (the plant at `initial_T_w_b`) to its end, ticks t_k = start + k * period; the
/// last tick is the first at or after the reference's end.
ClosedLoopRun runClosedLoop(const ReferenceTrajectory& reference, const TrackingParams& params,
                            const Pose2& initial_T_w_b, const PlantStep& plant);

/// Position errors |p_actual(t) - p_desired(t)| over the actual samples, the desired
/// position interpolated at each sample's time (no alignment), in metres.
struct TrackingErrors {
  double rmse = 0.0;
  double max = 0.0;
  double final = 0.0;  ///< at the last sample
  std::size_t count = 0;
};
/// Precondition: `actual` not empty.
TrackingErrors trackingErrors(const std::vector<TimedPose2>& actual,
                              const ReferenceTrajectory& desired);
/// The RMS of the errors above (m).
double trackingRmse(const std::vector<TimedPose2>& actual, const ReferenceTrajectory& desired);

/// A kinematic unicycle: g' = g (v, 0, w), integrated exactly over fixed steps of at
/// most `step_ns` while the velocity is constant. With `lag_s` > 0 the actual velocity
/// follows the command as a first-order lag (time constant lag_s); each step then moves
/// with that step's exact mean velocity.
class KinematicUnicycle {
 public:
  /// Preconditions (throw InvalidArgument): lag_s >= 0, step_ns > 0.
  explicit KinematicUnicycle(const Pose2& start, double lag_s = 0.0, TimeNs step_ns = kNsPerMs);

  /// Holds `cmd` for `duration_ns` (>= 0); returns the new pose.
  Pose2 advance(const VelocityCommand& cmd, TimeNs duration_ns);
  const Pose2& pose() const { return T_w_b_; }
  /// The actual (lagged) body velocity.
  const VelocityCommand& velocity() const { return velocity_; }
  /// This unicycle as a PlantStep (it must outlive the returned function).
  PlantStep plant();

 private:
  Pose2 T_w_b_;
  VelocityCommand velocity_;
  double lag_s_;
  TimeNs step_ns_;
};

}  // namespace clb::control
