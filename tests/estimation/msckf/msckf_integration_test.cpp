// The msckf estimator in a closed-loop episode: the rendered office along s1 at 1 m/s,
// the KLT front end, a modelled 30 ms latency (deterministic).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {
namespace {

TEST(MsckfEpisode, ClosedLoopS1TracksThePath) {
  const Experiment e = loadExperiment("default",
                                      {"estimator=msckf", "latency=constant_30ms", "trajectory=s1",
                                       "mode=closed", "estimator.start_duration_s=3"},
                                      std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs");
  const EpisodeRecord rec = runEpisode(e, {.progress = false});
  const nlohmann::json s = summarize(e, rec);
  std::printf("%s\n", s.dump().c_str());
  EXPECT_TRUE(s["failure"].is_null()) << s["failure"];
  const double tracking = s["tracking"]["rmse_m"].get<double>();
  const double estimation = s["estimation"]["rmse_m"].get<double>();
  EXPECT_TRUE(std::isfinite(tracking) && std::isfinite(estimation));
  EXPECT_LT(tracking, 0.3);
  EXPECT_LT(estimation, 0.3);
  for (const auto& sample : rec.estimate) ASSERT_TRUE(sample.T_w_b.matrix().allFinite());
}

}  // namespace
}  // namespace clb::sim
