#pragma once
/// \file The 6-DoF pose graph of the `orb` design's loop closure (our own implementation),
/// solved with Ceres: camera poses joined by measured relative poses (odometry between
/// consecutive keyframes, covisibility, loop closures), some poses held fixed, the others
/// moved so that the whitened relative-pose errors are least squares.
///
/// Poses are T_w_c (camera to world). Each free pose is a unit quaternion (on Ceres's
/// Eigen quaternion manifold) and a translation; there is no robust loss, so the edges
/// given must be inliers.
#include <vector>

#include "clbench/core/geometry.hpp"

namespace clb::estimation::orb {

/// A relative-pose constraint between poses i and j: the measured pose of j in i's frame,
/// T_i_j = T_w_i^-1 T_w_j.
struct PoseGraphEdge {
  int i = 0, j = 0;  ///< indices into PoseGraph::T_w_c; i != j
  SE3 T_i_j = SE3::Identity();
  double sigma_t_m = 0.01;     ///< translation sigma, m; > 0
  double sigma_r_rad = 0.001;  ///< rotation sigma, rad; > 0
};

/// The poses, which of them are held, and the edges between them.
struct PoseGraph {
  std::vector<SE3> T_w_c;   ///< poses (camera to world), optimized in place
  std::vector<bool> fixed;  ///< per pose; at least one fixed
  std::vector<PoseGraphEdge> edges;
};

struct PoseGraphOptions {
  int iterations = 20;  ///< Levenberg-Marquardt iterations, at most
};

/// Costs are Ceres's: half the sum of the squared whitened residuals.
struct PoseGraphSummary {
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;  ///< Levenberg-Marquardt iterations run (successful or not)
};

/// Optimizes the free poses in place (Levenberg-Marquardt, sparse normal Cholesky with
/// SuiteSparse). Residual per edge: (R_i^T (t_j - t_i) - t_ij) / sigma_t and the rotation
/// error 2 vec(q_ij^-1 q_i^-1 q_j) / sigma_r (norm 2 sin(angle / 2), the same for either
/// sign of the quaternions). Fixed poses, and poses that no edge reaches, are left bit for
/// bit as they were; the free ones come back with orthonormal rotations. Precondition (CLB_CHECK,
/// which aborts): one fixed flag per pose, at least one fixed pose, edge indices in range and
/// distinct, sigmas > 0.
PoseGraphSummary optimizePoseGraph(PoseGraph& graph, const PoseGraphOptions& options = {});

}  // namespace clb::estimation::orb
