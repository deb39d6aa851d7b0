// The msckf measurement model: Jacobians against numeric differentiation, triangulation,
// the feature null-space projection and the unobservable directions.
#include <gtest/gtest.h>

#include "clbench/estimation/msckf/measurement.hpp"
#include "msckf_synthetic.hpp"

namespace clb::estimation::msckf {
namespace {

using testing::testRig;

ClonePose poseAt(double x, double y, double yaw, double roll = 0.0) {
  return ClonePose{rotationFromRollPitchYaw(roll, 0.02, yaw), Vec3(x, y, 0.3)};
}

TEST(MsckfMeasurement, JacobiansMatchNumericDifferentiation) {
  const StereoRig rig = testRig();
  const ClonePose pose = poseAt(0.4, -0.2, 0.3, 0.05);
  const Vec3 p_f = pose.R_w_i * Vec3(4.0, 0.7, -0.4) + pose.p_w_i;
  MatX H_x(4, 6), H_f(4, 3);
  observationJacobians(pose, rig, p_f, true, H_x, H_f);
  const VecX z0 = *predictObservation(pose, rig, p_f, true);
  constexpr double kEps = 1e-6;
  for (int j = 0; j < 6; ++j) {
    ClonePose plus = pose, minus = pose;
    Vec3 d = Vec3::Zero();
    d[j % 3] = kEps;
    if (j < 3) {
      plus.R_w_i = expSO3(d) * pose.R_w_i;
      minus.R_w_i = expSO3(-d) * pose.R_w_i;
    } else {
      plus.p_w_i += d;
      minus.p_w_i -= d;
    }
    const VecX numeric =
        (*predictObservation(plus, rig, p_f, true) - *predictObservation(minus, rig, p_f, true)) /
        (2 * kEps);
    EXPECT_LT((numeric - H_x.col(j)).norm(), 1e-7 * (1.0 + numeric.norm())) << "clone column " << j;
  }
  for (int j = 0; j < 3; ++j) {
    const Vec3 d = kEps * Vec3::Unit(j);
    const VecX numeric = (*predictObservation(pose, rig, p_f + d, true) -
                          *predictObservation(pose, rig, p_f - d, true)) /
                         (2 * kEps);
    EXPECT_LT((numeric - H_f.col(j)).norm(), 1e-7 * (1.0 + numeric.norm()))
        << "feature column " << j;
  }
  EXPECT_GT(H_x.norm(), 0.1);  // not trivially zero
  EXPECT_EQ(z0.size(), 4);
}

/// A feature seen by four clones (stereo in all but the last) without noise.
struct Track {
  std::vector<ClonePose> poses{poseAt(0, 0, 0), poseAt(0.3, 0.05, 0.05), poseAt(0.6, 0.05, 0.1),
                               poseAt(0.9, 0.0, 0.12)};
  Vec3 p_f{5.0, 0.8, 0.9};
  std::vector<StereoObservation> observations(const StereoRig& rig) const {
    std::vector<StereoObservation> out;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const bool stereo = k + 1 < poses.size();
      const VecX z = *predictObservation(poses[k], rig, p_f, stereo);
      StereoObservation o{static_cast<std::int64_t>(k), z.head<2>(), Vec2::Zero(), stereo};
      if (stereo) o.right = z.tail<2>();
      out.push_back(o);
    }
    return out;
  }
  /// Stacked residual z - h(p) and Jacobians at the feature position `p`.
  void linearize(const StereoRig& rig, const Vec3& p, MatX& H_x, MatX& H_f, VecX& r) const {
    const std::vector<StereoObservation> obs = observations(rig);
    const Eigen::Index m = 14;
    H_x = MatX::Zero(m, 6 * static_cast<Eigen::Index>(poses.size()));
    H_f.resize(m, 3);
    r.resize(m);
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const int rows = obs[k].rows();
      VecX z(rows);
      z.head<2>() = obs[k].left;
      if (obs[k].has_right) z.tail<2>() = obs[k].right;
      r.segment(row, rows) = z - *predictObservation(poses[k], rig, p, obs[k].has_right);
      observationJacobians(poses[k], rig, p, obs[k].has_right,
                           H_x.block(row, 6 * static_cast<Eigen::Index>(k), rows, 6),
                           H_f.middleRows(row, rows));
      row += rows;
    }
  }
};

TEST(MsckfMeasurement, TriangulationRecoversANoiseFreePoint) {
  const StereoRig rig = testRig();
  const Track t;
  const std::optional<Vec3> p =
      triangulate(t.poses, t.observations(rig), rig, TriangulationLimits{});
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - t.p_f).norm(), 1e-8);
  // a point beyond max_depth is rejected
  TriangulationLimits far;
  far.max_depth = 3.0;
  EXPECT_FALSE(triangulate(t.poses, t.observations(rig), rig, far).has_value());
}

TEST(MsckfMeasurement, NullspaceProjectionRemovesTheFeatureError) {
  const StereoRig rig = testRig();
  const Track t;
  MatX H_x, H_f;
  VecX r;
  const Vec3 p_wrong = t.p_f + Vec3(0.03, -0.02, 0.05);
  t.linearize(rig, p_wrong, H_x, H_f, r);
  // the projected feature Jacobian vanishes
  MatX H_f_projected = H_f;
  VecX dummy = r;
  projectOnFeatureNullspace(H_f, H_f_projected, dummy);
  EXPECT_EQ(H_f_projected.rows(), 11);
  EXPECT_LT(H_f_projected.norm(), 1e-12 * H_f.norm());
  // the projected residual does not depend on the feature position to first order: moving the
  // linearization point by d changes it by O(d^2) only, while the raw residual changes by O(d)
  MatX H_x2, H_f2;
  VecX r2;
  const Vec3 d(1e-4, -2e-4, 1e-4);
  t.linearize(rig, p_wrong + d, H_x2, H_f2, r2);
  const double raw_change = (r2 - r).norm();
  projectOnFeatureNullspace(H_f, H_x, r);
  VecX r2_projected = r2;
  MatX H_x2_unused = H_x2;
  projectOnFeatureNullspace(H_f, H_x2_unused, r2_projected);  // the same projection A^T
  EXPECT_GT(raw_change, 1e-6);
  EXPECT_LT((r2_projected - r).norm(), 1e-3 * raw_change);
}

TEST(MsckfMeasurement, GlobalYawAndPositionAreInTheNullspace) {
  // rotating everything about world z, or shifting it, leaves the measurements unchanged:
  // H_x N_x + H_f N_f = 0 for N = (e_z, -hat(p) e_z) per clone, -hat(p_f) e_z for the
  // feature (yaw), and (0, I) per clone, I for the feature (position)
  const StereoRig rig = testRig();
  const Track t;
  MatX H_x, H_f;
  VecX r;
  t.linearize(rig, t.p_f, H_x, H_f, r);
  const Eigen::Index nc = static_cast<Eigen::Index>(t.poses.size());
  MatX N_x = MatX::Zero(6 * nc, 4), N_f(3, 4);
  const Vec3 ez = Vec3::UnitZ();
  for (Eigen::Index k = 0; k < nc; ++k) {
    N_x.block<3, 1>(6 * k, 0) = ez;
    N_x.block<3, 1>(6 * k + 3, 0) = -hat(t.poses[static_cast<std::size_t>(k)].p_w_i) * ez;
    N_x.block<3, 3>(6 * k + 3, 1).setIdentity();
  }
  N_f << -hat(t.p_f) * ez, Mat3::Identity();
  EXPECT_LT((H_x * N_x + H_f * N_f).norm(), 1e-10 * H_x.norm());
  projectOnFeatureNullspace(H_f, H_x, r);
  EXPECT_LT((H_x * N_x).norm(), 1e-10 * H_f.norm());
}

TEST(MsckfMeasurement, ChiSquareQuantiles) {
  EXPECT_NEAR(chiSquareQuantile95(1), 3.841, 1e-3);
  EXPECT_NEAR(chiSquareQuantile95(30), 43.773, 1e-3);
  EXPECT_NEAR(chiSquareQuantile95(31), 44.985, 0.05);  // Wilson-Hilferty from here
  EXPECT_NEAR(chiSquareQuantile95(100), 124.342, 0.1);
}

}  // namespace
}  // namespace clb::estimation::msckf
