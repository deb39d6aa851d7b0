#include "clbench/estimation/orb/optimization.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "clbench/core/error.hpp"
#include "solver_options.hpp"

namespace clb::estimation::orb {

namespace {

/// Pose parameters: angle-axis of R_c_w, then t_c_w.
using PoseBlock = std::array<double, 6>;

PoseBlock toBlock(const SE3& T_c_w) {
  const Vec3 w = logSO3(T_c_w.linear());
  const Vec3 t = T_c_w.translation();
  return {w.x(), w.y(), w.z(), t.x(), t.y(), t.z()};
}

SE3 fromBlock(const PoseBlock& b) {
  return makeSE3(expSO3(Vec3(b[0], b[1], b[2])), Vec3(b[3], b[4], b[5]));
}

struct Intrinsics {
  double fx, fy, cx, cy, bf;
  explicit Intrinsics(const sensors::CameraParams& c)
      : fx(c.fx()), fy(c.fy()), cx(c.cx()), cy(c.cy()), bf(c.fx() * c.baseline) {}
};

/// The stereo residual of a point whose left u is `u` and bf / z is `bf_z`, unwhitened (px):
/// the disparity u - u_right against bf / z, or, with disparity_info 0, the right u as a pixel.
template <typename T>
T stereoResidual(const ImageObservation& o, const T& u, const T& bf_z) {
  if (o.disparity_info > 0.0) return bf_z - T(o.uv.x() - o.u_right);
  return u - bf_z - T(o.u_right);
}

/// The information (1/px^2) of stereoResidual.
double stereoInfo(const ImageObservation& o) {
  return o.disparity_info > 0.0 ? o.disparity_info : o.info;
}

/// Whitened reprojection residuals (2: left u, v; 3: and the disparity or right u) of a world
/// point.
template <typename T>
bool residuals(const Intrinsics& k, const ImageObservation& o, double sqrt_info, const T* pose,
               const T* p_w, T* r) {
  T p_c[3];
  ceres::AngleAxisRotatePoint(pose, p_w, p_c);
  for (int i = 0; i < 3; ++i) p_c[i] += pose[3 + i];
  if (p_c[2] <= T(1e-6)) return false;
  const T inv_z = T(1.0) / p_c[2];
  const T u = T(k.fx) * p_c[0] * inv_z + T(k.cx);
  r[0] = T(sqrt_info) * (u - T(o.uv.x()));
  r[1] = T(sqrt_info) * (T(k.fy) * p_c[1] * inv_z + T(k.cy) - T(o.uv.y()));
  if (o.stereo()) r[2] = T(std::sqrt(stereoInfo(o))) * stereoResidual(o, u, T(k.bf) * inv_z);
  return true;
}

/// Pose-only: the world point is a constant.
struct PoseCost {
  Intrinsics k;
  ImageObservation o;
  Vec3 p;
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T p_w[3] = {T(p.x()), T(p.y()), T(p.z())};
    return residuals(k, o, std::sqrt(o.info), pose, p_w, r);
  }
};

/// Bundle adjustment: pose and point both free.
struct BundleCost {
  Intrinsics k;
  ImageObservation o;
  template <typename T>
  bool operator()(const T* pose, const T* p_w, T* r) const {
    return residuals(k, o, std::sqrt(o.info), pose, p_w, r);
  }
};

/// The tilt prior of one pose: the world's up axis in the camera frame against the prior's.
/// (also the heading prior: the world's x axis)
struct TiltCost {
  Vec3 axis_w;  ///< the world axis
  Vec3 axis_c;  ///< where the prior sees it in the camera frame
  double inv_sigma;
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T a[3] = {T(axis_w[0]), T(axis_w[1]), T(axis_w[2])};
    T u[3];
    ceres::AngleAxisRotatePoint(pose, a, u);
    for (int i = 0; i < 3; ++i) r[i] = T(inv_sigma) * (u[i] - T(axis_c[i]));
    return true;
  }
};

/// The tilt prior's residual blocks on one pose: the up axis, and the heading if active.
std::vector<ceres::CostFunction*> tiltCosts(const TiltPrior& t) {
  std::vector<ceres::CostFunction*> out;
  if (t.active()) {
    out.push_back(new ceres::AutoDiffCostFunction<TiltCost, 3, 6>(
        new TiltCost{Vec3::UnitZ(), t.up_c.normalized(), 1.0 / t.sigma_rad}));
  }
  if (t.headingActive()) {
    out.push_back(new ceres::AutoDiffCostFunction<TiltCost, 3, 6>(
        new TiltCost{Vec3::UnitX(), t.x_c.normalized(), 1.0 / t.heading_sigma_rad}));
  }
  return out;
}

void addTiltPrior(ceres::Problem& problem, const TiltPrior& t, double* pose) {
  for (ceres::CostFunction* cost : tiltCosts(t)) problem.AddResidualBlock(cost, nullptr, pose);
}

ceres::CostFunction* poseCost(const Intrinsics& k, const ImageObservation& o, const Vec3& p) {
  if (o.stereo()) return new ceres::AutoDiffCostFunction<PoseCost, 3, 6>(new PoseCost{k, o, p});
  return new ceres::AutoDiffCostFunction<PoseCost, 2, 6>(new PoseCost{k, o, p});
}

ceres::CostFunction* bundleCost(const Intrinsics& k, const ImageObservation& o) {
  if (o.stereo()) return new ceres::AutoDiffCostFunction<BundleCost, 3, 6, 3>(new BundleCost{k, o});
  return new ceres::AutoDiffCostFunction<BundleCost, 2, 6, 3>(new BundleCost{k, o});
}

double threshold(const ImageObservation& o) { return o.stereo() ? kChi2Stereo : kChi2Mono; }

}  // namespace

TiltPrior TiltPrior::inMovedWorld(const Mat3& R_new_old) const {
  if (x_c.squaredNorm() == 0.0 || up_c.squaredNorm() == 0.0) return *this;
  Mat3 R_c_w;
  R_c_w.col(0) = x_c;
  R_c_w.col(2) = up_c;
  R_c_w.col(1) = up_c.cross(x_c);
  const Mat3 moved = R_c_w * R_new_old.transpose();
  TiltPrior out = *this;
  if (!heading_fixed) out.x_c = moved.col(0);
  out.up_c = moved.col(2);
  return out;
}

TiltPrior tiltPrior(const SE3& T_c_w, double sigma_rad, double heading_sigma_rad) {
  return {T_c_w.linear().col(2), sigma_rad, T_c_w.linear().col(0), heading_sigma_rad};
}

double reprojectionChi2(const sensors::CameraParams& camera, const SE3& T_c_w, const Vec3& p_w,
                        const ImageObservation& obs) {
  const Vec3 p_c = T_c_w * p_w;
  if (p_c.z() <= 1e-6) return std::numeric_limits<double>::infinity();
  const Intrinsics k(camera);
  const double u = k.fx * p_c.x() / p_c.z() + k.cx;
  const double v = k.fy * p_c.y() / p_c.z() + k.cy;
  double e2 = (u - obs.uv.x()) * (u - obs.uv.x()) + (v - obs.uv.y()) * (v - obs.uv.y());
  double chi2 = obs.info * e2;
  if (obs.stereo()) {
    const double e = stereoResidual(obs, u, k.bf / p_c.z());
    chi2 += stereoInfo(obs) * e * e;
  }
  return chi2;
}

PoseOnlyResult optimizePose(const sensors::CameraParams& camera, const SE3& T_c_w0,
                            const std::vector<Vec3>& p_w, const std::vector<ImageObservation>& obs,
                            const PoseOnlyOptions& options) {
  CLB_CHECK(p_w.size() == obs.size(), "optimizePose: ", p_w.size(), " points but ", obs.size(),
            " observations");
  const Intrinsics k(camera);
  PoseOnlyResult out;
  out.T_c_w = T_c_w0;
  out.inlier.assign(obs.size(), true);
  for (std::size_t i = 0; i < obs.size(); ++i)
    out.inlier[i] = std::isfinite(reprojectionChi2(camera, T_c_w0, p_w[i], obs[i]));
  for (int round = 0; round < options.rounds; ++round) {
    PoseBlock pose = toBlock(out.T_c_w);
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    int used = 0;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (!out.inlier[i]) continue;
      // robust in the first half of the rounds, plain least squares once outliers are out
      ceres::LossFunction* loss =
          round < options.rounds / 2 ? new ceres::HuberLoss(std::sqrt(threshold(obs[i]))) : nullptr;
      problem.AddResidualBlock(poseCost(k, obs[i], p_w[i]), loss, pose.data());
      ++used;
    }
    if (used < 3) break;
    addTiltPrior(problem, options.tilt, pose.data());
    ceres::Solver::Options so;
    quietOptions(so, options.iterations);
    so.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    out.T_c_w = fromBlock(pose);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      out.inlier[i] = reprojectionChi2(camera, out.T_c_w, p_w[i], obs[i]) <= threshold(obs[i]);
    }
  }
  out.inliers = static_cast<int>(std::count(out.inlier.begin(), out.inlier.end(), true));
  return out;
}

std::vector<bool> bundleAdjust(const sensors::CameraParams& camera, BundleProblem& bp,
                               const BundleOptions& options) {
  CLB_CHECK(bp.fixed.size() == bp.T_c_w.size(), "bundleAdjust: one fixed flag per pose");
  CLB_CHECK(std::find(bp.fixed.begin(), bp.fixed.end(), true) != bp.fixed.end(),
            "bundleAdjust: no fixed pose");
  CLB_CHECK(bp.tilt.empty() || bp.tilt.size() == bp.T_c_w.size(),
            "bundleAdjust: one tilt prior per pose, or none");
  const Intrinsics k(camera);
  std::vector<PoseBlock> poses;
  poses.reserve(bp.T_c_w.size());
  for (const SE3& T : bp.T_c_w) poses.push_back(toBlock(T));
  std::vector<std::array<double, 3>> points;
  points.reserve(bp.p_w.size());
  for (const Vec3& p : bp.p_w) points.push_back({p.x(), p.y(), p.z()});

  ceres::Problem problem;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<bool> pose_used(poses.size(), false), point_used(points.size(), false);
  for (const BundleProblem::Edge& e : bp.edges) {
    const std::size_t pi = static_cast<std::size_t>(e.pose), qi = static_cast<std::size_t>(e.point);
    if (!std::isfinite(reprojectionChi2(camera, bp.T_c_w[pi], bp.p_w[qi], e.obs)))
      continue;  // behind the camera
    problem.AddResidualBlock(bundleCost(k, e.obs),
                             new ceres::HuberLoss(std::sqrt(threshold(e.obs))), poses[pi].data(),
                             points[qi].data());
    if (!pose_used[pi]) {
      pose_used[pi] = true;
      ordering->AddElementToGroup(poses[pi].data(), 1);
      if (bp.fixed[pi]) problem.SetParameterBlockConstant(poses[pi].data());
    }
    if (!point_used[qi]) {
      point_used[qi] = true;
      ordering->AddElementToGroup(points[qi].data(), 0);
    }
  }
  for (std::size_t i = 0; i < bp.tilt.size(); ++i) {
    if (pose_used[i] && !bp.fixed[i]) addTiltPrior(problem, bp.tilt[i], poses[i].data());
  }
  if (problem.NumResidualBlocks() > 0) {
    ceres::Solver::Options so;
    quietOptions(so, options.iterations);
    so.linear_solver_type = ceres::SPARSE_SCHUR;
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    so.linear_solver_ordering = ordering;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!bp.fixed[i]) bp.T_c_w[i] = fromBlock(poses[i]);
  }
  for (std::size_t i = 0; i < points.size(); ++i)
    bp.p_w[i] = Vec3(points[i][0], points[i][1], points[i][2]);
  std::vector<bool> outlier(bp.edges.size());
  for (std::size_t i = 0; i < bp.edges.size(); ++i) {
    const BundleProblem::Edge& e = bp.edges[i];
    outlier[i] =
        reprojectionChi2(camera, bp.T_c_w[static_cast<std::size_t>(e.pose)],
                         bp.p_w[static_cast<std::size_t>(e.point)], e.obs) > threshold(e.obs);
  }
  return outlier;
}

}  // namespace clb::estimation::orb
