// The baselines' measurements: the synthetic estimator's drift.
#include "clbench/estimation/baselines.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "clbench/estimation/estimator_params.hpp"
#include "clbench/estimation/truth.hpp"

namespace clb::estimation {
namespace {

class NoMark final : public ReadyMark {
 public:
  void ready() override {}
};

/// The synthetic estimator's measured positions of the frames `frames` (of a straight drive
/// along x at 1 m/s, a frame every 1/30 s), without white noise, seed `seed`.
std::vector<Vec3> syntheticPositions(const std::vector<std::int64_t>& frames, std::uint64_t seed,
                                     double drift_percent) {
  EstimatorParams p;
  p.id = "synthetic";
  SyntheticParams& s = p.as<SyntheticParams>();
  s.drift_percent = drift_percent;
  s.yaw_drift_deg_per_m = 0.0;
  s.noise_sigma_p = 0.0;
  s.noise_sigma_q = 0.0;
  const std::unique_ptr<Estimator> e = p.create({.streams = RandomStreams(seed)});
  TruthAware* truth = truthChannel(*e);
  EXPECT_NE(truth, nullptr);
  std::vector<Vec3> out;
  NoMark mark;
  for (const std::int64_t k : frames) {
    const TimeNs t_ns = k * 33'333'333;
    SE3 T_w_b = SE3::Identity();
    T_w_b.translation() = Vec3(static_cast<double>(k) / 30.0, 0.0, 0.0);
    truth->captureTruth(k, t_ns, T_w_b);
    const VisualResult r = e->processFrame({.index = k, .t_ns = t_ns, .images = nullptr}, mark);
    EXPECT_TRUE(r.has_pose);
    out.push_back(r.T_w_b.translation());
  }
  return out;
}

TEST(Synthetic, DriftDependsOnTheDistanceNotOnTheFramesMeasured) {
  // every frame of 20 m, and every third frame (a busy estimator's latest-frame drops)
  std::vector<std::int64_t> all, every_third;
  for (std::int64_t k = 0; k <= 600; ++k) {
    all.push_back(k);
    if (k % 3 == 0) every_third.push_back(k);
  }
  const std::vector<Vec3> a = syntheticPositions(all, 7, 2.0);
  const std::vector<Vec3> b = syntheticPositions(every_third, 7, 2.0);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const Vec3 drift_a = a[3 * i] - Vec3(static_cast<double>(3 * i) / 30.0, 0, 0);
    const Vec3 drift_b = b[i] - Vec3(static_cast<double>(3 * i) / 30.0, 0, 0);
    ASSERT_NEAR((drift_a - drift_b).norm(), 0.0, 1e-9) << "frame " << 3 * i;
  }
  // 2 % of 20 m at most, in a wandering direction: more than half of it in 20 m
  const double drift_m = (a.back() - Vec3(20.0, 0, 0)).norm();
  EXPECT_LE(drift_m, 0.02 * 20.0 + 1e-9);
  EXPECT_GT(drift_m, 0.5 * 0.02 * 20.0);
  // another seed, another drift
  EXPECT_GT((syntheticPositions(all, 8, 2.0).back() - a.back()).norm(), 1e-3);
}

}  // namespace
}  // namespace clb::estimation
