#include "clbench/metrics/tracking_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace clb::metrics {

Association associate(const Trajectory& reference, const Trajectory& estimate, TimeNs max_dt_ns) {
  Association a;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    if (const auto j = nearestSample(reference, estimate[i].t_ns, max_dt_ns)) {
      a.pairs.emplace_back(*j, i);
    } else {
      ++a.unmatched;
    }
  }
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
    s.median = 0.5 * (s.median + *std::max_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(mid)));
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
    out.push_back(radToDeg(angleBetween(Quat(reference[r].T_w_b.linear()), Quat(estimate[e].T_w_b.linear()))));
  }
  return out;
}

double trackLoss(TimeNs valid_span_ns, TimeNs planned_duration_ns) {
  if (planned_duration_ns <= 0) return 0.0;
  const double ratio = static_cast<double>(valid_span_ns) / static_cast<double>(planned_duration_ns);
  return std::clamp(1.0 - ratio, 0.0, 1.0);
}

}  // namespace clb::metrics
