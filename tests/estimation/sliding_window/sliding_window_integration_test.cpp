// The sliding_window estimator in closed loop on s1 (rendered images, modelled latency):
// it tracks the trajectory, never outputs a non-finite pose, and is deterministic.
#include <gtest/gtest.h>

#include <filesystem>

#include "clbench/core/random.hpp"
#include "clbench/io/tum.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {
namespace {

const std::filesystem::path kConfigs = std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs";

Experiment experiment() {
  return loadExperiment("default",
                        {"estimator=sliding_window", "latency=constant_30ms", "trajectory=s1",
                         "mode=closed", "estimator.start_duration_s=2"},
                        kConfigs);
}

TEST(SlidingWindowEpisode, ClosedLoopOnS1TracksTheTrajectory) {
  const Experiment e = experiment();
  const EpisodeRecord r = runEpisode(e, {.progress = false, .stop_ns = fromSeconds(24.0)});
  const nlohmann::json s = summarize(e, r);
  std::printf("tracking %s\nestimation %s\n", s["tracking"].dump().c_str(),
              s["estimation"].dump().c_str());
  EXPECT_TRUE(r.failure.empty()) << r.failure;
  for (const auto& p : r.estimate) ASSERT_TRUE(p.T_w_b.matrix().allFinite());
  // 22 s of s1 (about a third of the loop) steered by the estimate
  EXPECT_GT(r.estimate.size(), 1000u);
  EXPECT_LT(s["tracking"]["rmse_m"].get<double>(), 0.25);
  EXPECT_LT(s["estimation"]["rmse_m"].get<double>(), 0.25);
}

TEST(SlidingWindowEpisode, ModelledLatencyIsBitForBitReproducible) {
  const Experiment e = experiment();
  const EpisodeRecord a = runEpisode(e, {.progress = false, .stop_ns = fromSeconds(4.0)});
  const EpisodeRecord b = runEpisode(e, {.progress = false, .stop_ns = fromSeconds(4.0)});
  ASSERT_GT(a.estimate.size(), 100u);
  EXPECT_EQ(stableHash(io::toTum(a.estimate)), stableHash(io::toTum(b.estimate)));
}

}  // namespace
}  // namespace clb::sim
