#include "clbench/control/path.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::control {

HermitePath::HermitePath(std::vector<Waypoint> waypoints, double samples_per_metre)
    : waypoints_(std::move(waypoints)) {
  if (waypoints_.size() < 2) throw InvalidArgument("a path needs at least 2 waypoints");
  if (!(samples_per_metre > 0.0)) {
    throw InvalidArgument("path samples_per_metre must be > 0, got " +
                          std::to_string(samples_per_metre));
  }
  std::vector<double> cumulative{0.0};
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    const double chord = (waypoints_[i].p - waypoints_[i - 1].p).norm();
    if (!(chord > 1e-9)) {
      throw InvalidArgument("waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) +
                            " are at the same position");
    }
    cumulative.push_back(cumulative.back() + chord);
  }
  polyline_length_ = cumulative.back();
  knots_.reserve(cumulative.size());
  for (double c : cumulative) knots_.push_back(c / polyline_length_);
  knots_.back() = 1.0;

  // arc-length table, uniform in u
  const auto n =
      static_cast<std::size_t>(std::max(2.0, std::ceil(samples_per_metre * polyline_length_)));
  table_u_.resize(n + 1);
  arc_.resize(n + 1);
  Vec2 previous = pointAtU(0.0);
  arc_[0] = 0.0;
  for (std::size_t k = 0; k <= n; ++k) {
    table_u_[k] = static_cast<double>(k) / static_cast<double>(n);
    if (k == 0) continue;
    const Vec2 p = pointAtU(table_u_[k]);
    arc_[k] = arc_[k - 1] + (p - previous).norm();
    previous = p;
  }
}

void HermitePath::locate(double u, std::size_t& segment, double& tau) const {
  u = std::clamp(u, 0.0, 1.0);
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), u);
  segment = static_cast<std::size_t>(std::distance(knots_.begin(), it));
  segment = std::clamp<std::size_t>(segment, 1, knots_.size() - 1) - 1;
  const double du = knots_[segment + 1] - knots_[segment];
  tau = std::clamp((u - knots_[segment]) / du, 0.0, 1.0);
}

namespace {
Vec2 headingVector(double yaw) { return Vec2(std::cos(yaw), std::sin(yaw)); }
}  // namespace

Vec2 HermitePath::pointAtU(double u) const {
  std::size_t i = 0;
  double t = 0.0;
  locate(u, i, t);
  const Waypoint& a = waypoints_[i];
  const Waypoint& b = waypoints_[i + 1];
  // tangents dP/dtau = L * du_i * heading = chord_i * heading
  const double chord = polyline_length_ * (knots_[i + 1] - knots_[i]);
  const Vec2 m0 = chord * headingVector(a.yaw);
  const Vec2 m1 = chord * headingVector(b.yaw);
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
  const double h10 = t3 - 2.0 * t2 + t;
  const double h01 = -2.0 * t3 + 3.0 * t2;
  const double h11 = t3 - t2;
  return h00 * a.p + h10 * m0 + h01 * b.p + h11 * m1;
}

Vec2 HermitePath::derivativeAtU(double u) const {
  std::size_t i = 0;
  double t = 0.0;
  locate(u, i, t);
  const Waypoint& a = waypoints_[i];
  const Waypoint& b = waypoints_[i + 1];
  const double du = knots_[i + 1] - knots_[i];
  const double chord = polyline_length_ * du;
  const Vec2 m0 = chord * headingVector(a.yaw);
  const Vec2 m1 = chord * headingVector(b.yaw);
  const double t2 = t * t;
  const double d00 = 6.0 * t2 - 6.0 * t;
  const double d10 = 3.0 * t2 - 4.0 * t + 1.0;
  const double d01 = -6.0 * t2 + 6.0 * t;
  const double d11 = 3.0 * t2 - 2.0 * t;
  return (d00 * a.p + d10 * m0 + d01 * b.p + d11 * m1) / du;
}

double HermitePath::uAtArcLength(double s) const {
  s = std::clamp(s, 0.0, length());
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  if (it == arc_.end()) return 1.0;
  const auto k =
      static_cast<std::size_t>(std::distance(arc_.begin(), it));  // arc_[k-1] <= s < arc_[k]
  const double span = arc_[k] - arc_[k - 1];
  const double alpha = span > 0.0 ? (s - arc_[k - 1]) / span : 0.0;
  return table_u_[k - 1] + alpha * (table_u_[k] - table_u_[k - 1]);
}

Vec2 HermitePath::unitTangent(double s) const {
  const double u = uAtArcLength(s);
  const Vec2 d = derivativeAtU(u);
  const double n = d.norm();
  if (n > 1e-12) return d / n;
  std::size_t i = 0;
  double t = 0.0;
  locate(u, i, t);
  return headingVector(t < 0.5 ? waypoints_[i].yaw : waypoints_[i + 1].yaw);
}

std::vector<Vec2> HermitePath::sample(double step) const {
  if (!(step > 0.0)) throw InvalidArgument("path sample step must be > 0");
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(length() / step)));
  std::vector<Vec2> points;
  points.reserve(n + 1);
  for (std::size_t k = 0; k <= n; ++k) {
    points.push_back(point(length() * static_cast<double>(k) / static_cast<double>(n)));
  }
  return points;
}

}  // namespace clb::control
