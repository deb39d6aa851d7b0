// Good-feature selection: the projection Jacobian against numeric differentiation of the
// documented pose perturbation, and the greedy / stochastic-greedy log-determinant
// selection against brute force and the (1 - 1/e) guarantee of submodular maximisation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/estimation/gf/good_features.hpp"

namespace clb::estimation::gf {
namespace {

/// Random visible points (1-10 m ahead), 70 % with a stereo row.
std::vector<FeatureJacobian> randomCandidates(std::size_t n, Rng& rng,
                                              const sensors::CameraParams& camera) {
  std::vector<FeatureJacobian> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = rng.uniform(1.0, 10.0);
    const Vec3 p(rng.uniform(-0.9, 0.9) * z, rng.uniform(-0.6, 0.6) * z, z);
    out.push_back(projectionJacobian(p, camera, 1.0, rng.uniform() < 0.7));
  }
  return out;
}

/// Pixels (u_left, v_left, u_right) of world point p_w seen from T_c_w.
Vec3 stereoPixels(const SE3& T_c_w, const Vec3& p_w, const sensors::CameraParams& camera) {
  const Vec3 p = T_c_w * p_w;
  return Vec3(camera.fx() * p.x() / p.z() + camera.cx(), camera.fy() * p.y() / p.z() + camera.cy(),
              camera.fx() * (p.x() - camera.baseline) / p.z() + camera.cx());
}

TEST(GoodFeatures, JacobianMatchesNumericDifferentiation) {
  const sensors::CameraParams camera;
  const SE3 T_c_w = expSE3((Vec6() << 0.3, -0.2, 1.0, 0.1, -0.4, 0.25).finished());
  const double sigma = 0.7;
  for (const Vec3& p_c : {Vec3(0.4, -0.3, 2.0), Vec3(-1.5, 0.8, 4.5), Vec3(0.05, 0.02, 0.6)}) {
    const Vec3 p_w = T_c_w.inverse() * p_c;
    for (const bool stereo : {false, true}) {
      const FeatureJacobian f = projectionJacobian(p_c, camera, sigma, stereo);
      EXPECT_EQ(f.rows, stereo ? 3 : 2);
      const double h = 1e-6;
      for (int j = 0; j < 6; ++j) {
        Vec6 d = Vec6::Zero();
        d[j] = h;
        // the documented convention: T_c_w <- Exp(delta) T_c_w
        const Vec3 diff = (stereoPixels(expSE3(d) * T_c_w, p_w, camera) -
                           stereoPixels(expSE3(-d) * T_c_w, p_w, camera)) /
                          (2 * h * sigma);
        for (int r = 0; r < 3; ++r) {
          const double expected = r < f.rows ? diff[r] : 0.0;
          EXPECT_NEAR(f.J(r, j), expected, 1e-4 * (1.0 + std::abs(expected)))
              << "row " << r << " col " << j;
        }
      }
    }
  }
  EXPECT_THROW(projectionJacobian(Vec3(0, 0, -1), camera, 1.0, false), InvalidArgument);
  EXPECT_THROW(projectionJacobian(Vec3(0, 0, 1), camera, 0.0, false), InvalidArgument);
}

GoodFeatureParams greedy(int budget) {
  GoodFeatureParams p;
  p.budget = budget;
  p.selection = Selection::kGreedy;
  return p;
}

TEST(GoodFeatures, IncrementalLogDetMatchesDirectEvaluation) {
  Rng rng(1);
  const std::vector<FeatureJacobian> c = randomCandidates(60, rng, sensors::CameraParams{});
  const SelectionResult r = selectGoodFeatures(c, greedy(15), nullptr);
  ASSERT_EQ(r.selected.size(), 15u);
  EXPECT_NEAR(r.logdet, logDetInformation(c, r.selected, Mat6::Identity()),
              1e-9 * std::abs(r.logdet));
  // each pick is distinct
  std::vector<std::size_t> sorted = r.selected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
}

TEST(GoodFeatures, LazyGreedyPicksWhatPlainGreedyPicks) {
  // plain greedy by direct log-determinants: every remaining candidate at every step
  Rng rng(7);
  const sensors::CameraParams camera;
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<FeatureJacobian> c = randomCandidates(80, rng, camera);
    std::vector<std::size_t> plain;
    std::vector<char> used(c.size(), 0);
    for (int step = 0; step < 20; ++step) {
      std::size_t best = c.size();
      double best_value = -1e300;
      for (std::size_t i = 0; i < c.size(); ++i) {
        if (used[i]) continue;
        std::vector<std::size_t> with = plain;
        with.push_back(i);
        const double v = logDetInformation(c, with, Mat6::Identity());
        if (v > best_value) {
          best_value = v;
          best = i;
        }
      }
      used[best] = 1;
      plain.push_back(best);
    }
    EXPECT_EQ(selectGoodFeatures(c, greedy(20), nullptr).selected, plain) << "trial " << trial;
  }
}

TEST(GoodFeatures, GreedyFirstPickIsTheSingleBest) {
  Rng rng(2);
  const sensors::CameraParams camera;
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<FeatureJacobian> c = randomCandidates(25, rng, camera);
    std::size_t best = 0;
    double best_value = -1e300;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const double v = logDetInformation(c, {i}, Mat6::Identity());
      if (v > best_value) {
        best_value = v;
        best = i;
      }
    }
    const SelectionResult r5 = selectGoodFeatures(c, greedy(5), nullptr);
    EXPECT_EQ(r5.selected.front(), best);
    // k = 1: greedy is the optimum
    const SelectionResult r1 = selectGoodFeatures(c, greedy(1), nullptr);
    ASSERT_EQ(r1.selected.size(), 1u);
    EXPECT_EQ(r1.selected.front(), best);
    EXPECT_NEAR(r1.logdet, best_value, 1e-9 * std::abs(best_value));
  }
}

/// Calls `visit` on every k-subset of {0 .. n-1}.
void forEachSubset(std::size_t n, std::size_t k,
                   const std::function<void(const std::vector<std::size_t>&)>& visit) {
  std::vector<std::size_t> s(k);
  for (std::size_t i = 0; i < k; ++i) s[i] = i;
  while (true) {
    visit(s);
    std::size_t i = k;
    while (i > 0 && s[i - 1] == n - k + i - 1) --i;
    if (i == 0) return;
    ++s[i - 1];
    for (std::size_t j = i; j < k; ++j) s[j] = s[j - 1] + 1;
  }
}

TEST(GoodFeatures, GreedyIsWithinTheSubmodularBoundOfBruteForce) {
  // f(S) = logdet(H0 + sum_S) - logdet(H0) is monotone submodular with f({}) = 0, so
  // greedy achieves f >= (1 - 1/e) max f (Nemhauser et al.); it is never above the optimum
  Rng rng(3);
  const sensors::CameraParams camera;
  const double bound = 1.0 - std::exp(-1.0);
  double worst_ratio = 1.0;
  int exact = 0;
  const int trials = 20;
  for (int trial = 0; trial < trials; ++trial) {
    // a weak prior and monocular points make the choice matter more
    std::vector<FeatureJacobian> c = randomCandidates(10, rng, camera);
    for (FeatureJacobian& f : c) {
      f.J.row(2).setZero();
      f.rows = 2;
    }
    const Mat6 prior = 1e-2 * Mat6::Identity();
    const double f0 = logDetInformation(c, {}, prior);
    double opt = -1e300;
    forEachSubset(10, 3, [&](const std::vector<std::size_t>& s) {
      opt = std::max(opt, logDetInformation(c, s, prior));
    });
    const SelectionResult g = selectGoodFeatures(c, prior, greedy(3), nullptr);
    EXPECT_LE(g.logdet, opt + 1e-9);
    const double ratio = (g.logdet - f0) / (opt - f0);
    EXPECT_GE(ratio, bound) << "trial " << trial;
    worst_ratio = std::min(worst_ratio, ratio);
    exact += g.logdet >= opt - 1e-9 ? 1 : 0;
  }
  std::printf("greedy / optimum gain over %d sets (n = 10, k = 3): worst %.4f, exact in %d\n",
              trials, worst_ratio, exact);
}

TEST(GoodFeatures, StochasticGreedyIsCloseToGreedyAndDeterministic) {
  Rng rng(4);
  const std::vector<FeatureJacobian> c = randomCandidates(600, rng, sensors::CameraParams{});
  const double f0 = logDetInformation(c, {}, Mat6::Identity());
  const SelectionResult g = selectGoodFeatures(c, greedy(60), nullptr);
  GoodFeatureParams params;
  params.budget = 60;
  params.selection = Selection::kStochasticGreedy;
  params.stochastic_epsilon = 0.1;
  Rng a(9), b(9);
  const SelectionResult s1 = selectGoodFeatures(c, params, &a);
  const SelectionResult s2 = selectGoodFeatures(c, params, &b);
  EXPECT_EQ(s1.selected, s2.selected);
  ASSERT_EQ(s1.selected.size(), 60u);
  const double ratio = (s1.logdet - f0) / (g.logdet - f0);
  std::printf("stochastic greedy (epsilon 0.1, %d of 600 per step) / greedy gain: %.4f\n",
              static_cast<int>(std::ceil(600.0 / 60.0 * std::log(10.0))), ratio);
  EXPECT_LE(ratio, 1.0 + 1e-9);
  EXPECT_GE(ratio, 0.97);
  // random choice as the reference: the selection must beat it clearly
  Rng pick(5);
  std::vector<std::size_t> random_subset;
  for (std::size_t i = 0; i < 60; ++i) random_subset.push_back(pick.uniformIndex(600));
  EXPECT_GT(s1.logdet, logDetInformation(c, random_subset, Mat6::Identity()));
}

TEST(GoodFeatures, BudgetAtLeastNReturnsAll) {
  Rng rng(6);
  const std::vector<FeatureJacobian> c = randomCandidates(12, rng, sensors::CameraParams{});
  for (const Selection s : {Selection::kGreedy, Selection::kStochasticGreedy}) {
    GoodFeatureParams params;
    params.budget = 12;
    params.selection = s;
    const SelectionResult r = selectGoodFeatures(c, params, &rng);
    ASSERT_EQ(r.selected.size(), 12u);
    for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(r.selected[i], i);
    EXPECT_NEAR(r.logdet, logDetInformation(c, r.selected, Mat6::Identity()),
                1e-9 * std::abs(r.logdet));
  }
  EXPECT_TRUE(selectGoodFeatures({}, greedy(5), nullptr).selected.empty());
}

TEST(GoodFeatures, StereoRowAddsInformation) {
  const sensors::CameraParams camera;
  const Vec3 p(0.5, 0.2, 3.0);
  const std::vector<FeatureJacobian> c = {projectionJacobian(p, camera, 1.0, false),
                                          projectionJacobian(p, camera, 1.0, true)};
  EXPECT_GT(logDetInformation(c, {1}, Mat6::Identity()),
            logDetInformation(c, {0}, Mat6::Identity()));
  EXPECT_EQ(selectGoodFeatures(c, greedy(1), nullptr).selected.front(), 1u);
}

TEST(GoodFeatureParams, LoadsTheSelectionByName) {
  GoodFeatureParams params;
  config::loadText("budget: 80\nselection: greedy\n", "test", params);
  EXPECT_EQ(params.budget, 80);
  EXPECT_EQ(params.selection, Selection::kGreedy);
  EXPECT_THROW(config::loadText("selection: lazy\n", "test", params), ConfigError);
  EXPECT_THROW(config::loadText("stochastic_epsilon: 0\n", "test", params), ConfigError);
}

}  // namespace
}  // namespace clb::estimation::gf
