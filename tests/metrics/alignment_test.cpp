#include "clbench/metrics/alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clbench/core/error.hpp"

namespace clb::metrics {
namespace {

// a 3-D path with varied orientations: a helix with roll and pitch wobble
Trajectory helix(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * i;
    t.push_back({i * 10 * kNsPerMs,
                 makeSE3(rotationFromRollPitchYaw(0.1 * std::sin(s), 0.05 * std::cos(2 * s), s),
                         Vec3(2 * std::cos(s), 2 * std::sin(s), 0.1 * s))});
  }
  return t;
}

// est = T^-1 applied to ref (with scale 1/s): the alignment must recover T and s
Trajectory transformed(const Trajectory& ref, const SE3& T_ref_est, double scale) {
  Trajectory est;
  const SE3 T_est_ref = T_ref_est.inverse();
  for (const StampedPose& p : ref) {
    est.push_back({p.t_ns, makeSE3(T_est_ref.linear() * p.T_w_b.linear(),
                                   T_est_ref * p.T_w_b.translation() / scale)});
  }
  return est;
}

Association identityPairs(std::size_t n) {
  Association a;
  for (std::size_t i = 0; i < n; ++i) a.pairs.emplace_back(i, i);
  return a;
}

double maxPositionError(const Trajectory& a, const Trajectory& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, (a[i].T_w_b.translation() - b[i].T_w_b.translation()).norm());
  return m;
}

TEST(Alignment, ParsesAndNamesEveryKind) {
  for (Alignment k : {Alignment::kNone, Alignment::kSE3, Alignment::kPosYaw, Alignment::kSim3})
    EXPECT_EQ(parseAlignment(alignmentName(k)), k);
  try {
    parseAlignment("umeyama");
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("none, se3, posyaw, sim3"), std::string::npos) << e.what();
  }
}

TEST(Alignment, Se3RecoversAKnownTransformExactly) {
  const Trajectory ref = helix(80);
  const SE3 T = makeSE3(rotationFromRollPitchYaw(0.3, -0.2, 1.1), Vec3(1.0, -2.0, 0.5));
  const Trajectory est = transformed(ref, T, 1.0);
  const AlignmentResult a = align(ref, est, identityPairs(ref.size()), Alignment::kSE3);
  EXPECT_LT((a.T_ref_est.matrix() - T.matrix()).norm(), 1e-9);
  EXPECT_EQ(a.scale, 1.0);
  const Trajectory aligned = applyAlignment(est, a);
  EXPECT_LT(maxPositionError(aligned, ref), 1e-9);
  // orientations come along: the aligned estimate equals the reference
  for (std::size_t i = 0; i < ref.size(); ++i)
    EXPECT_LT(angleBetween(Quat(aligned[i].T_w_b.linear()), Quat(ref[i].T_w_b.linear())), 1e-9);
}

TEST(Alignment, Sim3RecoversTransformAndScale) {
  const Trajectory ref = helix(80);
  const SE3 T = makeSE3(rotationFromRollPitchYaw(-0.4, 0.1, -2.0), Vec3(-3.0, 0.2, 1.5));
  const Trajectory est = transformed(ref, T, 0.37);  // the estimate is 1/0.37 too large
  const AlignmentResult a = align(ref, est, identityPairs(ref.size()), Alignment::kSim3);
  EXPECT_NEAR(a.scale, 0.37, 1e-12);
  EXPECT_LT((a.T_ref_est.matrix() - T.matrix()).norm(), 1e-9);
  EXPECT_LT(maxPositionError(applyAlignment(est, a), ref), 1e-9);
  // SE3 on the same data cannot absorb the scale
  const AlignmentResult rigid = align(ref, est, identityPairs(ref.size()), Alignment::kSE3);
  EXPECT_GT(maxPositionError(applyAlignment(est, rigid), ref), 0.1);
}

TEST(Alignment, PosYawRecoversYawAndTranslationAndKeepsRollPitch) {
  const Trajectory ref = helix(80);
  const SE3 T = makeSE3(rotationFromYaw(2.5), Vec3(4.0, 1.0, -0.3));
  const Trajectory est = transformed(ref, T, 1.0);
  const AlignmentResult a = align(ref, est, identityPairs(ref.size()), Alignment::kPosYaw);
  EXPECT_LT((a.T_ref_est.matrix() - T.matrix()).norm(), 1e-9);
  EXPECT_LT(maxPositionError(applyAlignment(est, a), ref), 1e-9);

  // a tilted estimate: posyaw must not rotate roll or pitch away, SE3 does
  const SE3 tilted = makeSE3(rotationFromRollPitchYaw(0.2, 0.1, 0.7), Vec3(1.0, 2.0, 3.0));
  const Trajectory est_tilted = transformed(ref, tilted, 1.0);
  const AlignmentResult y = align(ref, est_tilted, identityPairs(ref.size()), Alignment::kPosYaw);
  const Mat3 R = y.T_ref_est.linear();
  EXPECT_NEAR(R(2, 2), 1.0, 1e-12);  // the z axis stays put: a rotation about z only
  EXPECT_NEAR(R(0, 2), 0.0, 1e-12);
  EXPECT_NEAR(R(1, 2), 0.0, 1e-12);
  const AlignmentResult full = align(ref, est_tilted, identityPairs(ref.size()), Alignment::kSE3);
  EXPECT_LT(maxPositionError(applyAlignment(est_tilted, full), ref), 1e-9);
  EXPECT_GT(maxPositionError(applyAlignment(est_tilted, y), ref), 0.05);
}

TEST(Alignment, NoneIsTheIdentity) {
  const Trajectory ref = helix(10);
  const Trajectory est = transformed(ref, makeSE3(Mat3::Identity(), Vec3(1, 0, 0)), 1.0);
  const AlignmentResult a = align(ref, est, identityPairs(ref.size()), Alignment::kNone);
  EXPECT_TRUE(a.T_ref_est.matrix().isIdentity(0.0));
  EXPECT_EQ(a.scale, 1.0);
  EXPECT_EQ(applyAlignment(est, a)[3].T_w_b.matrix(), est[3].T_w_b.matrix());
}

TEST(Alignment, RejectsDegenerateInputs) {
  const Trajectory ref = helix(80);
  for (Alignment k : {Alignment::kSE3, Alignment::kSim3})
    EXPECT_THROW(align(ref, ref, identityPairs(2), k), InvalidArgument) << alignmentName(k);
  EXPECT_THROW(align(ref, ref, identityPairs(1), Alignment::kPosYaw), InvalidArgument);
  EXPECT_NO_THROW(align(ref, ref, identityPairs(2), Alignment::kPosYaw));

  Trajectory straight;  // collinear positions leave the rotation about the line free
  for (int i = 0; i < 20; ++i)
    straight.push_back({i, makeSE3(Mat3::Identity(), Vec3(0.1 * i, 0.2 * i, 0))});
  try {
    align(straight, straight, identityPairs(straight.size()), Alignment::kSE3);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
  // a straight line still fixes the yaw
  EXPECT_NO_THROW(align(straight, straight, identityPairs(straight.size()), Alignment::kPosYaw));
  Trajectory vertical;  // no horizontal spread: the yaw is free
  for (int i = 0; i < 20; ++i)
    vertical.push_back({i, makeSE3(Mat3::Identity(), Vec3(0, 0, 0.1 * i))});
  EXPECT_THROW(align(vertical, vertical, identityPairs(vertical.size()), Alignment::kPosYaw),
               InvalidArgument);
  Association out_of_range = identityPairs(3);
  out_of_range.pairs.back().first = 1000;
  EXPECT_THROW(align(ref, ref, out_of_range, Alignment::kSE3), InvalidArgument);
}

}  // namespace
}  // namespace clb::metrics
