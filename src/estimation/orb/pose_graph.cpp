#include "clbench/estimation/orb/pose_graph.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include <ceres/ceres.h>

#include "clbench/core/error.hpp"
#include "solver_options.hpp"

namespace clb::estimation::orb {

namespace {

/// Pose parameters: the quaternion of R_w_c in Eigen's order (x, y, z, w), then t_w_c.
/// Two Ceres parameter blocks: the first four on the quaternion manifold, the last three.
using PoseBlock = std::array<double, 7>;

PoseBlock toBlock(const SE3& T_w_c) {
  const Quat q = Quat(T_w_c.linear()).normalized();
  const Vec3 t = T_w_c.translation();
  return {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()};
}

SE3 fromBlock(const PoseBlock& b) {
  return makeSE3(Quat(b[3], b[0], b[1], b[2]).normalized(), Vec3(b[4], b[5], b[6]));
}

/// One relative-pose edge: translation error in i's frame, then rotation error, whitened.
struct EdgeCost {
  Quat q_j_i;  ///< the measured rotation, inverted
  Vec3 t_i_j;
  double inv_sigma_t, inv_sigma_r;

  template <typename T>
  bool operator()(const T* q_w_i, const T* t_w_i, const T* q_w_j, const T* t_w_j, T* r) const {
    using Q = Eigen::Quaternion<T>;
    using V = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Q> qi(q_w_i), qj(q_w_j);
    const Eigen::Map<const V> ti(t_w_i), tj(t_w_j);
    const Q qi_inv = qi.conjugate();  // unit quaternions on the manifold
    const V dt = qi_inv * (tj - ti) - t_i_j.template cast<T>();
    // no sign choice needed: -q gives the residual's negative, so the same cost
    const Q dq = q_j_i.template cast<T>() * (qi_inv * qj);
    for (int k = 0; k < 3; ++k) {
      r[k] = T(inv_sigma_t) * dt[k];
      r[3 + k] = T(2.0 * inv_sigma_r) * dq.vec()[k];
    }
    return true;
  }
};

ceres::CostFunction* edgeCost(const PoseGraphEdge& e) {
  const Quat q_i_j = Quat(e.T_i_j.linear()).normalized();
  return new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(new EdgeCost{
      q_i_j.conjugate(), e.T_i_j.translation(), 1.0 / e.sigma_t_m, 1.0 / e.sigma_r_rad});
}

}  // namespace

PoseGraphSummary optimizePoseGraph(PoseGraph& graph, const PoseGraphOptions& options) {
  const std::size_t n = graph.T_w_c.size();
  CLB_CHECK(graph.fixed.size() == n, "optimizePoseGraph: ", graph.fixed.size(), " fixed flags for ",
            n, " poses");
  CLB_CHECK(std::find(graph.fixed.begin(), graph.fixed.end(), true) != graph.fixed.end(),
            "optimizePoseGraph: no fixed pose");
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const PoseGraphEdge& e = graph.edges[k];
    CLB_CHECK(e.i >= 0 && e.j >= 0 && static_cast<std::size_t>(e.i) < n &&
                  static_cast<std::size_t>(e.j) < n,
              "optimizePoseGraph: edge ", k, " joins poses ", e.i, " and ", e.j, " of ", n);
    CLB_CHECK(e.i != e.j, "optimizePoseGraph: edge ", k, " joins pose ", e.i, " to itself");
    CLB_CHECK(e.sigma_t_m > 0.0 && e.sigma_r_rad > 0.0, "optimizePoseGraph: edge ", k,
              " has sigmas ", e.sigma_t_m, " m and ", e.sigma_r_rad, " rad");
  }

  std::vector<PoseBlock> poses;
  poses.reserve(n);
  for (const SE3& T : graph.T_w_c) poses.push_back(toBlock(T));

  ceres::Problem problem;
  std::vector<bool> used(n, false);
  auto addPose = [&](std::size_t p) {
    if (used[p]) return;
    used[p] = true;
    double* q = poses[p].data();
    double* t = poses[p].data() + 4;
    problem.AddParameterBlock(q, 4, new ceres::EigenQuaternionManifold);
    problem.AddParameterBlock(t, 3);
    if (graph.fixed[p]) {
      problem.SetParameterBlockConstant(q);
      problem.SetParameterBlockConstant(t);
    }
  };
  for (const PoseGraphEdge& e : graph.edges) {
    const std::size_t i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    addPose(i);
    addPose(j);
    problem.AddResidualBlock(edgeCost(e), nullptr, poses[i].data(), poses[i].data() + 4,
                             poses[j].data(), poses[j].data() + 4);
  }

  PoseGraphSummary out;
  if (problem.NumResidualBlocks() == 0) return out;
  ceres::Solver::Options so;
  quietOptions(so, options.iterations);
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;

  for (std::size_t p = 0; p < n; ++p) {
    if (used[p] && !graph.fixed[p]) graph.T_w_c[p] = fromBlock(poses[p]);
  }
  return out;
}

}  // namespace clb::estimation::orb
