#include "clbench/metrics/relative_error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::metrics {

std::vector<RelativeErrorStats> relativeErrors(const Trajectory& ref, const Trajectory& est,
                                               const Association& pairs,
                                               const std::vector<double>& segments_m) {
  const auto& p = pairs.pairs;
  for (const auto& [r, e] : p) {
    if (r >= ref.size() || e >= est.size())
      throw InvalidArgument("relative error: a pair indexes outside its trajectory");
  }
  // distance travelled on the reference up to each pair
  std::vector<double> distance(p.size(), 0.0);
  for (std::size_t k = 1; k < p.size(); ++k) {
    distance[k] =
        distance[k - 1] +
        (ref[p[k].first].T_w_b.translation() - ref[p[k - 1].first].T_w_b.translation()).norm();
  }
  std::vector<RelativeErrorStats> out;
  out.reserve(segments_m.size());
  for (const double d : segments_m) {
    if (!(d > 0.0))
      throw InvalidArgument("relative error: segment lengths must be > 0 m, got " +
                            std::to_string(d));
    RelativeErrorStats s;
    s.segment_m = d;
    double sum_t2 = 0.0, sum_percent = 0.0, sum_rot = 0.0, sum_yaw = 0.0;
    // the end index only moves forward as the start does
    std::size_t j = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      j = std::max(j, i);
      while (j < p.size() && distance[j] - distance[i] < d) ++j;
      if (j == p.size()) break;
      const SE3 d_ref = ref[p[i].first].T_w_b.inverse() * ref[p[j].first].T_w_b;
      const SE3 d_est = est[p[i].second].T_w_b.inverse() * est[p[j].second].T_w_b;
      const SE3 E = d_ref.inverse() * d_est;
      const double t = E.translation().norm();
      sum_t2 += t * t;
      sum_percent += 100.0 * t / d;
      sum_rot += radToDeg(logSO3(E.linear()).norm());
      sum_yaw += radToDeg(std::abs(yawFromRotation(E.linear())));
      ++s.count;
    }
    if (s.count > 0) {
      const double n = static_cast<double>(s.count);
      s.trans_rmse_m = std::sqrt(sum_t2 / n);
      s.trans_mean_percent = sum_percent / n;
      s.rot_mean_deg = sum_rot / n;
      s.yaw_mean_deg = sum_yaw / n;
    }
    out.push_back(s);
  }
  return out;
}

double travelledDistance(const Trajectory& trajectory) {
  double sum = 0.0;
  for (std::size_t k = 1; k < trajectory.size(); ++k)
    sum += (trajectory[k].T_w_b.translation() - trajectory[k - 1].T_w_b.translation()).norm();
  return sum;
}

}  // namespace clb::metrics
