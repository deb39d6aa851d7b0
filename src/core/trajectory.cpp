#include "clbench/core/trajectory.hpp"

#include <algorithm>

namespace clb {
namespace {
auto firstNotBefore(const Trajectory& trajectory, TimeNs t_ns) {
  return std::lower_bound(trajectory.begin(), trajectory.end(), t_ns,
                          [](const StampedPose& p, TimeNs t) { return p.t_ns < t; });
}
}  // namespace

std::optional<SE3> interpolatePose(const Trajectory& trajectory, TimeNs t_ns) {
  if (trajectory.empty() || t_ns < trajectory.front().t_ns || t_ns > trajectory.back().t_ns) {
    return std::nullopt;
  }
  const auto hi = firstNotBefore(trajectory, t_ns);
  if (hi->t_ns == t_ns) return hi->T_w_b;
  const auto lo = hi - 1;
  const double alpha =
      static_cast<double>(t_ns - lo->t_ns) / static_cast<double>(hi->t_ns - lo->t_ns);
  return interpolate(lo->T_w_b, hi->T_w_b, alpha);
}

std::optional<std::size_t> nearestSample(const Trajectory& trajectory, TimeNs t_ns,
                                         TimeNs max_dt_ns) {
  if (trajectory.empty()) return std::nullopt;
  const auto hi = firstNotBefore(trajectory, t_ns);
  std::optional<std::size_t> best;
  TimeNs best_dt = max_dt_ns + 1;
  auto consider = [&](auto it) {
    const TimeNs dt = std::abs(it->t_ns - t_ns);
    if (dt < best_dt) {
      best_dt = dt;
      best = static_cast<std::size_t>(it - trajectory.begin());
    }
  };
  if (hi != trajectory.end()) consider(hi);
  if (hi != trajectory.begin()) consider(hi - 1);
  return best;
}

}  // namespace clb
