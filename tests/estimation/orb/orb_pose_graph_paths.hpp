#pragma once
// Synthetic pose graphs with known answers, shared by the pose-graph tests and benchmark.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/orb/pose_graph.hpp"

namespace clb::estimation::orb::paths {

/// The left camera's optical frame (z forward, x right, y down) on a body whose x is forward.
inline Mat3 cameraMount() {
  Mat3 R_b_c;
  R_b_c.col(0) = -Vec3::UnitY();
  R_b_c.col(1) = -Vec3::UnitZ();
  R_b_c.col(2) = Vec3::UnitX();
  return R_b_c;
}

/// `n` poses (T_w_c) evenly spaced counter-clockwise around a `side` x `side` square from
/// the origin, heading along the side. `wavy`: a camera mount and some height, roll and
/// pitch on top, so the rotations are not about one axis; otherwise a planar body.
inline std::vector<SE3> squarePath(int n, double side, bool wavy) {
  std::vector<SE3> out;
  const double step = 4.0 * side / n;
  for (int k = 0; k < n; ++k) {
    const double s = k * step;
    const int leg = std::min(3, static_cast<int>(std::floor(s / side + 1e-9)));
    const double a = s - leg * side;  // along the current leg
    const Vec2 corner[4] = {Vec2(0, 0), Vec2(side, 0), Vec2(side, side), Vec2(0, side)};
    const Vec2 dir[4] = {Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0), Vec2(0, -1)};
    const Vec2 xy = corner[leg] + a * dir[leg];
    const double yaw = leg * kPi / 2.0;
    if (!wavy) {
      out.push_back(makeSE3(rotationFromYaw(yaw), Vec3(xy.x(), xy.y(), 0.0)));
      continue;
    }
    const double phase = 2.0 * kPi * k / n;
    const Mat3 R_w_b =
        rotationFromRollPitchYaw(0.15 * std::sin(3.0 * phase), 0.1 * std::cos(2.0 * phase), yaw);
    out.push_back(
        makeSE3(R_w_b * cameraMount(), Vec3(xy.x(), xy.y(), 0.3 * std::sin(3.0 * phase))));
  }
  return out;
}

/// The exact edge between poses i and j of `T_w`.
inline PoseGraphEdge edgeBetween(const std::vector<SE3>& T_w, int i, int j, double sigma_t = 0.01,
                                 double sigma_r = 0.001) {
  const SE3 T_i_j = T_w[static_cast<std::size_t>(i)].inverse() * T_w[static_cast<std::size_t>(j)];
  return PoseGraphEdge{i, j, T_i_j, sigma_t, sigma_r};
}

inline double translationError(const SE3& a, const SE3& b) {
  return (a.translation() - b.translation()).norm();
}

inline PoseGraph graphOf(const std::vector<SE3>& initial, std::vector<PoseGraphEdge> edges) {
  PoseGraph g;
  g.T_w_c = initial;
  g.fixed.assign(initial.size(), false);
  g.fixed[0] = true;
  g.edges = std::move(edges);
  return g;
}

/// Sequential odometry edges along `truth` that each turn `yaw_deg` too far left and are
/// `scale` times too long, and the chain they dead-reckon from truth[0].
inline std::pair<std::vector<PoseGraphEdge>, std::vector<SE3>> driftingOdometry(
    const std::vector<SE3>& truth, double yaw_deg, double scale) {
  std::vector<PoseGraphEdge> edges;
  std::vector<SE3> chain{truth[0]};
  for (int k = 0; k + 1 < static_cast<int>(truth.size()); ++k) {
    PoseGraphEdge e = edgeBetween(truth, k, k + 1);
    e.T_i_j = makeSE3(e.T_i_j.linear() * rotationFromYaw(degToRad(yaw_deg)),
                      scale * e.T_i_j.translation());
    edges.push_back(e);
    chain.push_back(chain.back() * e.T_i_j);
  }
  return {edges, chain};
}

}  // namespace clb::estimation::orb::paths
