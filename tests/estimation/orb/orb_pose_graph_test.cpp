// The pose graph of the orb design's loop closure on synthetic paths with known answers:
// consistent edges change nothing, exact edges recover perturbed poses, and one loop edge
// pulls a drifting odometry chain back onto the truth.
#include "clbench/estimation/orb/pose_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "clbench/core/random.hpp"
#include "orb_pose_graph_paths.hpp"

namespace clb::estimation::orb {
namespace {
using namespace paths;  // squarePath, edgeBetween, graphOf, driftingOdometry

/// Sequential edges k -> k+1 and the loop edge last -> first, all exact.
std::vector<PoseGraphEdge> ringEdges(const std::vector<SE3>& T_w) {
  std::vector<PoseGraphEdge> out;
  const int n = static_cast<int>(T_w.size());
  for (int k = 0; k + 1 < n; ++k) out.push_back(edgeBetween(T_w, k, k + 1));
  out.push_back(edgeBetween(T_w, n - 1, 0));
  return out;
}

SE3 perturb(const SE3& T, double dp_m, double dq_rad, Rng& rng) {
  const Vec3 dq(rng.gaussian(), rng.gaussian(), rng.gaussian());
  const Vec3 dp(rng.gaussian(), rng.gaussian(), rng.gaussian());
  return makeSE3(T.linear() * expSO3(dq_rad * dq.normalized()),
                 T.translation() + dp_m * dp.normalized());
}

double rotationError(const SE3& a, const SE3& b) {
  return logSO3(a.linear().transpose() * b.linear()).norm();
}

/// A number for RecordProperty (the XML report), in scientific notation.
std::string sci(double x) {
  std::ostringstream os;
  os << std::scientific << x;
  return os.str();
}

TEST(OrbPoseGraph, ConsistentEdgesMoveNothing) {
  const std::vector<SE3> truth = squarePath(20, 6.0, true);
  PoseGraph g = graphOf(truth, ringEdges(truth));
  const PoseGraphSummary s = optimizePoseGraph(g);
  EXPECT_LT(s.initial_cost, 1e-18);
  EXPECT_LT(s.final_cost, 1e-18);
  ASSERT_EQ(g.T_w_c.size(), truth.size());
  double worst_t = 0.0, worst_r = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    worst_t = std::max(worst_t, translationError(g.T_w_c[k], truth[k]));
    worst_r = std::max(worst_r, rotationError(g.T_w_c[k], truth[k]));
  }
  RecordProperty("worst_translation_m", sci(worst_t));
  RecordProperty("worst_rotation_rad", sci(worst_r));
  EXPECT_LT(worst_t, 1e-9);
  EXPECT_LT(worst_r, 1e-9);
}

TEST(OrbPoseGraph, ExactEdgesRecoverPerturbedPoses) {
  Rng rng(21);
  const std::vector<SE3> truth = squarePath(20, 6.0, true);
  std::vector<SE3> start = truth;
  for (std::size_t k = 1; k < start.size(); ++k)
    start[k] = perturb(truth[k], 0.05, degToRad(2.0), rng);
  std::vector<PoseGraphEdge> edges = ringEdges(truth);
  for (int k = 0; k + 3 < 20; k += 3) edges.push_back(edgeBetween(truth, k, k + 3, 0.02, 0.002));
  PoseGraph g = graphOf(start, edges);
  const PoseGraphSummary s = optimizePoseGraph(g);
  EXPECT_GT(s.initial_cost, 1e3);
  EXPECT_LT(s.final_cost, 1e-12);
  EXPECT_GT(s.iterations, 0);
  double worst_t = 0.0, worst_r = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    worst_t = std::max(worst_t, translationError(g.T_w_c[k], truth[k]));
    worst_r = std::max(worst_r, rotationError(g.T_w_c[k], truth[k]));
    EXPECT_NEAR(g.T_w_c[k].linear().determinant(), 1.0, 1e-12) << k;
    EXPECT_LT((g.T_w_c[k].linear().transpose() * g.T_w_c[k].linear() - Mat3::Identity()).norm(),
              1e-12)
        << k;
  }
  RecordProperty("worst_translation_m", sci(worst_t));
  RecordProperty("worst_rotation_rad", sci(worst_r));
  EXPECT_LT(worst_t, 1e-6);
  EXPECT_LT(worst_r, 1e-6);
}

TEST(OrbPoseGraph, ALoopEdgeCorrectsADriftingChain) {
  // the square somewhere off the world's origin, so the fixed first pose is no identity
  const SE3 T_w_s = makeSE3(rotationFromRollPitchYaw(0.05, -0.03, 0.7), Vec3(3.0, -2.0, 1.0));
  std::vector<SE3> truth = squarePath(40, 10.0, false);
  for (SE3& T : truth) T = T_w_s * T;
  const int n = static_cast<int>(truth.size());
  // odometry: every step turns 0.3 deg too far left and is 1 % too long
  auto [edges, chain] = driftingOdometry(truth, 0.3, 1.01);
  edges.push_back(edgeBetween(truth, n - 1, 0, 0.001, 0.0001));  // the loop closure, 10x tighter
  PoseGraph g = graphOf(chain, edges);
  const double before = translationError(chain.back(), truth.back());
  ASSERT_GT(before, 1.0);  // the chain really drifted
  const PoseGraphSummary s = optimizePoseGraph(g);
  const double after = translationError(g.T_w_c.back(), truth.back());
  RecordProperty("last_error_before_m", sci(before));
  RecordProperty("last_error_after_m", sci(after));
  RecordProperty("initial_cost", sci(s.initial_cost));
  RecordProperty("final_cost", sci(s.final_cost));
  RecordProperty("iterations", s.iterations);
  EXPECT_LT(after, before / 5.0);
  EXPECT_TRUE(g.T_w_c[0].matrix() == chain[0].matrix());  // fixed: bit for bit
  EXPECT_LT(s.final_cost, s.initial_cost);
  // the loop edge now holds: the last pose sits where the loop closure puts it
  const SE3 loop = g.T_w_c.back().inverse() * g.T_w_c[0];
  EXPECT_LT(translationError(loop, edges.back().T_i_j), 0.01);
}

TEST(OrbPoseGraphDeathTest, AnEdgeOutOfRangeIsRefused) {
  const std::vector<SE3> truth = squarePath(4, 2.0, false);
  PoseGraph g = graphOf(truth, ringEdges(truth));
  g.edges[1].j = 4;
  EXPECT_DEATH(optimizePoseGraph(g), "edge 1 joins poses 1 and 4 of 4");
  g.edges[1].j = 2;
  g.edges[2].i = -1;
  EXPECT_DEATH(optimizePoseGraph(g), "edge 2 joins poses -1 and 3 of 4");
  g.edges[2].i = 2;
  g.fixed[0] = false;
  EXPECT_DEATH(optimizePoseGraph(g), "no fixed pose");
}

// Scale, not correctness: run by hand with --gtest_also_run_disabled_tests to time one
// optimization of 3000 poses, 3000 odometry edges and 3000 more (laps of a square).
}  // namespace
}  // namespace clb::estimation::orb
