#include "clbench/metrics/alignment.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::metrics {
namespace {

struct NamedAlignment {
  Alignment kind;
  std::string_view name;
};
constexpr NamedAlignment kAlignments[] = {{Alignment::kNone, "none"},
                                          {Alignment::kSE3, "se3"},
                                          {Alignment::kPosYaw, "posyaw"},
                                          {Alignment::kSim3, "sim3"}};

// paired positions, reference and estimate, one column per pair
struct PairedPositions {
  Eigen::Matrix3Xd ref, est;
};

PairedPositions pairedPositions(const Trajectory& reference, const Trajectory& estimate,
                                const Association& pairs) {
  PairedPositions p{Eigen::Matrix3Xd(3, pairs.pairs.size()),
                    Eigen::Matrix3Xd(3, pairs.pairs.size())};
  for (std::size_t i = 0; i < pairs.pairs.size(); ++i) {
    const auto [r, e] = pairs.pairs[i];
    if (r >= reference.size() || e >= estimate.size())
      throw InvalidArgument("alignment: a pair indexes outside its trajectory");
    p.ref.col(static_cast<Eigen::Index>(i)) = reference[r].T_w_b.translation();
    p.est.col(static_cast<Eigen::Index>(i)) = estimate[e].T_w_b.translation();
  }
  return p;
}

// Umeyama (1991): least-squares similarity (or rigid motion) from est to ref
AlignmentResult umeyama(const PairedPositions& p, bool with_scale) {
  const Eigen::Index n = p.ref.cols();
  if (n < 3)
    throw InvalidArgument("alignment: " + std::string(with_scale ? "sim3" : "se3") +
                          " needs at least 3 pose pairs, got " + std::to_string(n));
  const Vec3 mean_ref = p.ref.rowwise().mean();
  const Vec3 mean_est = p.est.rowwise().mean();
  const Eigen::Matrix3Xd ref = p.ref.colwise() - mean_ref;
  const Eigen::Matrix3Xd est = p.est.colwise() - mean_est;
  const Mat3 cov = ref * est.transpose() / static_cast<double>(n);
  const Eigen::JacobiSVD<Mat3> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 d = svd.singularValues();
  // rank 2 suffices (planar paths); collinear or coincident points leave a rotation free
  const double spread = std::sqrt((ref.squaredNorm() + est.squaredNorm()) / static_cast<double>(n));
  if (!(d(1) > 1e-9 * spread * spread))
    throw InvalidArgument(
        "alignment: the paired positions are collinear; the rotation is undetermined");
  Vec3 s = Vec3::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2) = -1.0;
  const Mat3 R = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  AlignmentResult a;
  if (with_scale) {
    const double var_est = est.squaredNorm() / static_cast<double>(n);
    a.scale = d.dot(s) / var_est;
  }
  a.T_ref_est = makeSE3(R, mean_ref - a.scale * R * mean_est);
  return a;
}

// yaw and translation: the 2-D rotation fit of the horizontal components, then z by the means
AlignmentResult positionAndYaw(const PairedPositions& p) {
  const Eigen::Index n = p.ref.cols();
  if (n < 2)
    throw InvalidArgument("alignment: posyaw needs at least 2 pose pairs, got " +
                          std::to_string(n));
  const Vec3 mean_ref = p.ref.rowwise().mean();
  const Vec3 mean_est = p.est.rowwise().mean();
  double sin_sum = 0.0, cos_sum = 0.0, spread = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec2 r = (p.ref.col(i) - mean_ref).head<2>();
    const Vec2 e = (p.est.col(i) - mean_est).head<2>();
    cos_sum += e.dot(r);
    sin_sum += e.x() * r.y() - e.y() * r.x();
    spread += e.squaredNorm() + r.squaredNorm();
  }
  if (!(std::hypot(sin_sum, cos_sum) > 1e-9 * spread))
    throw InvalidArgument(
        "alignment: the paired positions do not spread horizontally; the yaw is undetermined");
  const Mat3 R = rotationFromYaw(std::atan2(sin_sum, cos_sum));
  AlignmentResult a;
  a.T_ref_est = makeSE3(R, mean_ref - R * mean_est);
  return a;
}

}  // namespace

Alignment parseAlignment(std::string_view name) {
  for (const NamedAlignment& a : kAlignments) {
    if (a.name == name) return a.kind;
  }
  throw InvalidArgument("unknown alignment '" + std::string(name) +
                        "'; expected one of: none, se3, posyaw, sim3");
}

std::string_view alignmentName(Alignment kind) {
  for (const NamedAlignment& a : kAlignments) {
    if (a.kind == kind) return a.name;
  }
  CLB_CHECK(false, "unnamed alignment ", static_cast<int>(kind));
  return {};
}

AlignmentResult align(const Trajectory& reference, const Trajectory& estimate,
                      const Association& pairs, Alignment kind) {
  switch (kind) {
    case Alignment::kNone:
      return {};
    case Alignment::kSE3:
      return umeyama(pairedPositions(reference, estimate, pairs), false);
    case Alignment::kSim3:
      return umeyama(pairedPositions(reference, estimate, pairs), true);
    case Alignment::kPosYaw:
      return positionAndYaw(pairedPositions(reference, estimate, pairs));
  }
  CLB_CHECK(false, "unhandled alignment ", static_cast<int>(kind));
  return {};
}

Trajectory applyAlignment(const Trajectory& estimate, const AlignmentResult& alignment) {
  const Mat3 R = alignment.T_ref_est.linear();
  const Vec3 t = alignment.T_ref_est.translation();
  Trajectory out;
  out.reserve(estimate.size());
  for (const StampedPose& s : estimate) {
    out.push_back(
        {s.t_ns, makeSE3(R * s.T_w_b.linear(), alignment.scale * R * s.T_w_b.translation() + t)});
  }
  return out;
}

}  // namespace clb::metrics
