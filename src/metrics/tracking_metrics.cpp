#include "clbench/metrics/tracking_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

namespace clb::metrics {

namespace {

/// |a - b|, exact for any two stamps.
std::uint64_t stampDistance(TimeNs a, TimeNs b) {
  return a > b ? static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b)
               : static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
}

/// The index numpy's argmin of |stamps - t_ns| gives over `other` (non-decreasing stamps:
/// the nearest stamp, the earlier on a tie, the first pose of a repeated stamp), when it
/// is within `max_dt_ns`.
std::optional<std::size_t> nearestFirst(const Trajectory& other, TimeNs t_ns, TimeNs max_dt_ns) {
  if (other.empty() || max_dt_ns < 0) return std::nullopt;
  const auto before = [](const StampedPose& p, TimeNs t) { return p.t_ns < t; };
  // the first pose at or after t_ns, and the first pose of the latest stamp before it
  const auto later = std::lower_bound(other.begin(), other.end(), t_ns, before);
  auto best = later;
  if (later != other.begin()) {
    const auto earlier = std::lower_bound(other.begin(), later, (later - 1)->t_ns, before);
    if (later == other.end() ||
        stampDistance(earlier->t_ns, t_ns) <= stampDistance(later->t_ns, t_ns)) {
      best = earlier;
    }
  }
  if (stampDistance(best->t_ns, t_ns) > static_cast<std::uint64_t>(max_dt_ns)) return std::nullopt;
  return static_cast<std::size_t>(best - other.begin());
}

}  // namespace

Association associate(const Trajectory& reference, const Trajectory& estimate, TimeNs max_dt_ns) {
  Association a;
  std::vector<bool> paired(estimate.size(), false);
  // evo matches the poses of the shorter trajectory against the longer one
  if (estimate.size() > reference.size()) {
    for (std::size_t r = 0; r < reference.size(); ++r) {
      if (const auto e = nearestFirst(estimate, reference[r].t_ns, max_dt_ns)) {
        a.pairs.emplace_back(r, *e);
        paired[*e] = true;
      }
    }
  } else {
    for (std::size_t e = 0; e < estimate.size(); ++e) {
      if (const auto r = nearestFirst(reference, estimate[e].t_ns, max_dt_ns)) {
        a.pairs.emplace_back(*r, e);
        paired[e] = true;
      }
    }
  }
  a.unmatched = static_cast<std::size_t>(std::count(paired.begin(), paired.end(), false));
  return a;
}

ErrorStats errorStats(std::vector<double> errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0, sum2 = 0.0;
  s.min = errors.front();
  for (double e : errors) {
    sum += e;
    sum2 += e * e;
    s.max = std::max(s.max, e);
    s.min = std::min(s.min, e);
  }
  s.mean = sum / static_cast<double>(errors.size());
  s.rmse = std::sqrt(sum2 / static_cast<double>(errors.size()));
  double spread = 0.0;
  for (double e : errors) spread += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(spread / static_cast<double>(errors.size()));
  const std::size_t mid = errors.size() / 2;
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(mid), errors.end());
  s.median = errors[mid];
  if (errors.size() % 2 == 0) {
    s.median =
        0.5 * (s.median + *std::max_element(errors.begin(),
                                            errors.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return s;
}

std::vector<double> positionErrors(const Trajectory& reference, const Trajectory& estimate,
                                   const Association& association) {
  std::vector<double> out;
  out.reserve(association.pairs.size());
  for (const auto& [r, e] : association.pairs) {
    out.push_back((reference[r].T_w_b.translation() - estimate[e].T_w_b.translation()).norm());
  }
  return out;
}

std::vector<double> orientationErrorsDeg(const Trajectory& reference, const Trajectory& estimate,
                                         const Association& association) {
  std::vector<double> out;
  out.reserve(association.pairs.size());
  for (const auto& [r, e] : association.pairs) {
    out.push_back(radToDeg(
        angleBetween(Quat(reference[r].T_w_b.linear()), Quat(estimate[e].T_w_b.linear()))));
  }
  return out;
}

double trackLoss(TimeNs valid_span_ns, TimeNs planned_duration_ns) {
  if (planned_duration_ns <= 0) return 0.0;
  const double ratio =
      static_cast<double>(valid_span_ns) / static_cast<double>(planned_duration_ns);
  return std::clamp(1.0 - ratio, 0.0, 1.0);
}

}  // namespace clb::metrics
