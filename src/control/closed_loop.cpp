#include "clbench/control/closed_loop.hpp"

#include <cmath>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::control {

ClosedLoopRun runClosedLoop(const ReferenceTrajectory& reference, const TrackingParams& params,
                            const Pose2& initial_T_w_b, const PlantStep& plant) {
  const RateSchedule ticks(params.rate_hz, reference.startTime());
  const std::int64_t last = ticks.indexAtOrAfter(reference.endTime());
  ClosedLoopRun run;
  run.actual.reserve(static_cast<std::size_t>(last + 1));
  run.commands.reserve(static_cast<std::size_t>(last + 1));
  Pose2 pose = initial_T_w_b;
  for (std::int64_t k = 0; k <= last; ++k) {
    const TimeNs t = ticks.at(k);
    const VelocityCommand cmd = trackingCommand(pose, t, reference, params);
    run.actual.push_back({t, pose});
    run.commands.push_back(cmd);
    if (k < last) pose = plant(cmd, t, ticks.at(k + 1));
  }
  return run;
}

TrackingErrors trackingErrors(const std::vector<TimedPose2>& actual,
                              const ReferenceTrajectory& desired) {
  if (actual.empty()) throw InvalidArgument("tracking error of an empty trajectory");
  TrackingErrors e;
  double sum_sq = 0.0;
  for (const TimedPose2& a : actual) {
    const Pose2 d = desired.desired(a.t_ns).T_w_b;
    const double err = std::hypot(a.T_w_b.x - d.x, a.T_w_b.y - d.y);
    sum_sq += err * err;
    e.max = std::max(e.max, err);
    e.final = err;
  }
  e.count = actual.size();
  e.rmse = std::sqrt(sum_sq / static_cast<double>(e.count));
  return e;
}

double trackingRmse(const std::vector<TimedPose2>& actual, const ReferenceTrajectory& desired) {
  return trackingErrors(actual, desired).rmse;
}

KinematicUnicycle::KinematicUnicycle(const Pose2& start, double lag_s, TimeNs step_ns)
    : T_w_b_(start), lag_s_(lag_s), step_ns_(step_ns) {
  if (!(lag_s >= 0.0))
    throw InvalidArgument("unicycle lag must be >= 0 s, got " + std::to_string(lag_s));
  if (step_ns <= 0) throw InvalidArgument("unicycle step must be > 0 ns");
}

Pose2 KinematicUnicycle::advance(const VelocityCommand& cmd, TimeNs duration_ns) {
  CLB_CHECK(duration_ns >= 0, "cannot advance by a negative duration");
  const TimeNs n = (duration_ns + step_ns_ - 1) / step_ns_;
  for (TimeNs i = 0; i < n; ++i) {
    // steps of equal length in integer ns: the remainder goes to the first steps
    const TimeNs step = duration_ns / n + (i < duration_ns % n ? 1 : 0);
    const double h = toSeconds(step);
    VelocityCommand mean = cmd;
    if (lag_s_ > 0.0) {
      const double decay = std::exp(-h / lag_s_);
      const double mean_factor = lag_s_ / h * (1.0 - decay);
      mean = {cmd.v + (velocity_.v - cmd.v) * mean_factor,
              cmd.w + (velocity_.w - cmd.w) * mean_factor};
      velocity_ = {cmd.v + (velocity_.v - cmd.v) * decay, cmd.w + (velocity_.w - cmd.w) * decay};
    } else {
      velocity_ = cmd;
    }
    T_w_b_ = T_w_b_ * expSE2(Vec3(mean.v * h, 0.0, mean.w * h));
  }
  return T_w_b_;
}

PlantStep KinematicUnicycle::plant() {
  return [this](const VelocityCommand& cmd, TimeNs t_from_ns, TimeNs t_to_ns) {
    return advance(cmd, t_to_ns - t_from_ns);
  };
}

}  // namespace clb::control
