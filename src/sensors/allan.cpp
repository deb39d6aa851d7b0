#include "clbench/sensors/allan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "clbench/core/error.hpp"

namespace clb::sensors {

std::vector<AllanPoint> allanDeviation(std::span<const double> rate, double tau0_s,
                                       int points_per_decade) {
  const auto n = static_cast<std::int64_t>(rate.size());
  if (n < 3 || !(tau0_s > 0.0) || points_per_decade < 1) {
    throw InvalidArgument(
        internal::concat("allanDeviation needs >= 3 samples, tau0 > 0 and >= 1 point "
                         "per decade (got ",
                         n, " samples, tau0 ", tau0_s, ")"));
  }
  // theta_k = sum of the first k samples times tau0: the integrated signal (angle, velocity)
  std::vector<double> theta(static_cast<std::size_t>(n) + 1, 0.0);
  for (std::int64_t k = 0; k < n; ++k) {
    theta[static_cast<std::size_t>(k) + 1] =
        theta[static_cast<std::size_t>(k)] + rate[static_cast<std::size_t>(k)] * tau0_s;
  }
  const std::int64_t m_max = (n - 1) / 2;
  std::vector<AllanPoint> points;
  std::int64_t last_m = 0;
  for (int i = 0;; ++i) {
    const double m_real = std::pow(10.0, static_cast<double>(i) / points_per_decade);
    if (m_real > static_cast<double>(m_max)) break;
    const auto m = static_cast<std::int64_t>(std::floor(m_real));
    if (m == last_m) continue;
    last_m = m;
    // overlapping estimator: sigma^2 = sum_k (theta_k+2m - 2 theta_k+m + theta_k)^2 / (2 tau^2 (n -
    // 2m + 1))
    const std::int64_t terms = n + 1 - 2 * m;
    double sum = 0.0;
    for (std::int64_t k = 0; k < terms; ++k) {
      const auto j = static_cast<std::size_t>(k);
      const auto mm = static_cast<std::size_t>(m);
      const double d = theta[j + 2 * mm] - 2.0 * theta[j + mm] + theta[j];
      sum += d * d;
    }
    const double tau = static_cast<double>(m) * tau0_s;
    points.push_back({.tau_s = tau,
                      .adev = std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(terms))),
                      .m = m});
  }
  return points;
}

std::vector<AllanPoint> poolAllanCurves(const std::vector<std::vector<AllanPoint>>& curves) {
  CLB_CHECK(!curves.empty(), "poolAllanCurves needs at least one curve");
  std::vector<AllanPoint> pooled = curves.front();
  for (std::size_t i = 0; i < pooled.size(); ++i) {
    double sum = 0.0;
    for (const auto& curve : curves) {
      CLB_CHECK(curve.size() == pooled.size() && curve[i].m == pooled[i].m,
                "poolAllanCurves: curves differ in their cluster sizes");
      sum += curve[i].adev * curve[i].adev;
    }
    pooled[i].adev = std::sqrt(sum / static_cast<double>(curves.size()));
  }
  return pooled;
}

double AllanLine::at(double tau_s) const { return value_at_1s * std::pow(tau_s, slope); }

AllanLine fitAllanLine(const std::vector<AllanPoint>& points, double slope, double tau_min_s,
                       double tau_max_s) {
  AllanLine line;
  line.slope = slope;
  double sum_log = 0.0;
  double sum_weight = 0.0;
  for (const AllanPoint& p : points) {
    if (p.tau_s < tau_min_s || p.tau_s > tau_max_s || !(p.adev > 0.0)) continue;
    const double weight = 1.0 / p.tau_s;
    sum_log += weight * (std::log(p.adev) - slope * std::log(p.tau_s));
    sum_weight += weight;
    ++line.points_used;
  }
  line.value_at_1s = line.points_used > 0 ? std::exp(sum_log / sum_weight)
                                          : std::numeric_limits<double>::quiet_NaN();
  return line;
}

AllanNoiseReading readAllanNoise(const std::vector<AllanPoint>& points, double record_s) {
  CLB_CHECK(!points.empty(), "readAllanNoise needs an Allan curve");
  AllanNoiseReading r;
  const auto min_it =
      std::min_element(points.begin(), points.end(),
                       [](const AllanPoint& a, const AllanPoint& b) { return a.adev < b.adev; });
  r.tau_min_s = min_it->tau_s;
  r.white_line = fitAllanLine(points, -0.5, 0.0, r.tau_min_s / 10.0);
  r.white_density = r.white_line.at(1.0);
  r.random_walk_line = fitAllanLine(points, 0.5, 5.0 * r.tau_min_s, record_s / 8.0);
  r.random_walk = r.random_walk_line.at(3.0);
  return r;
}

}  // namespace clb::sensors
