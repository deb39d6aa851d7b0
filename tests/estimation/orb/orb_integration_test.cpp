// The orb and gf estimators in short closed-loop episodes on the first stretch of s1
// (rendered office, ADIS16448, modelled latency so the run is reproducible).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "clbench/core/random.hpp"
#include "clbench/io/euroc.hpp"
#include "clbench/io/tum.hpp"
#include "clbench/sim/dataset_episode.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sim/visual_pipeline.hpp"

namespace clb::sim {
namespace {

const std::filesystem::path kConfigs = std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs";

Experiment shortS1(const std::string& estimator, const std::string& waypoints) {
  return loadExperiment(
      "default",
      {"estimator=" + estimator, "trajectory=s1", "trajectory.waypoints=" + waypoints,
       "estimator.start_duration_s=1", "latency=constant_30ms", "mode=closed"},
      kConfigs);
}

TEST(OrbEpisode, ClosedLoopOnTheStartOfS1StaysNearThePath) {
  // s1's first three waypoints: a straight, a right turn, down the corridor (about 12 m)
  const Experiment e = shortS1("orb", "[[0, 0, 0], [5, 0, 0], [6.5, -1, -90], [7.5, -5.5, 0]]");
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const nlohmann::json s = summarize(e, r);
  std::printf("orb: tracking RMSE %.3f m, estimation RMSE %.3f m, track loss %.3f\n",
              s["tracking"]["rmse_m"].get<double>(), s["estimation"]["rmse_m"].get<double>(),
              s["track_loss_ratio"].get<double>());
  EXPECT_EQ(s["status"], "ok") << s["failure"];
  // a regression bound above the measured 0.116 m tracking RMSE (0.33 m with the earlier
  // front end); the targets are for whole episodes (docs/estimators/orb.md)
  EXPECT_LT(s["tracking"]["rmse_m"].get<double>(), 0.25);
  EXPECT_LT(s["track_loss_ratio"].get<double>(), 0.05);
}

// Two laps of a 4 m x 2 m loop, open loop, map reuse off so that only loop closure links
// the second lap to the first: the loops it closes (3 measured) move the map and, through
// the world correction, the fusion filter's state; tracking goes on through them.
// (Second lap 0.096 m since the loop's alignment is refined by a second guided match;
// 0.241 m before, against 0.242 m without loop closure.)
TEST(OrbEpisode, LoopClosureOnADoubleLapKeepsTracking) {
  const std::string lap =
      "[0, 0, 0], [4, 0, 0], [5, -1, -90], [4, -2, 180], [1, -2, 180], [0, -1, 90]";
  const Experiment e =
      loadExperiment("default",
                     {"estimator=gf", "trajectory=s1",
                      "trajectory.waypoints=[" + lap + ", " + lap + ", [1, 0, 0], [4, 0, 0]]",
                      "estimator.start_duration_s=1", "latency=constant_30ms", "mode=open",
                      "estimator.orb.reuse_keyframes=0", "estimator.orb.loop_min_age_frames=150"},
                     kConfigs);
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const nlohmann::json s = summarize(e, r);
  EXPECT_EQ(s["status"], "ok") << s["failure"];
  EXPECT_LT(s["track_loss_ratio"].get<double>(), 0.02);
  // position error over the second half of the estimates (the second lap)
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = r.estimate.size() / 2; i < r.estimate.size(); ++i) {
    const StampedPose& est = r.estimate[i];
    const auto it = std::lower_bound(r.actual.begin(), r.actual.end(), est.t_ns,
                                     [](const StampedPose& a, TimeNs t) { return a.t_ns < t; });
    if (it == r.actual.end() || it->t_ns != est.t_ns) continue;
    sum += (est.T_w_b.translation() - it->T_w_b.translation()).squaredNorm();
    ++n;
  }
  ASSERT_GT(n, 200u);
  const double rmse = std::sqrt(sum / static_cast<double>(n));
  std::printf("gf with loop closure, second lap position RMSE %.4f m\n", rmse);
  EXPECT_LT(rmse, 0.2);  // measured 0.096 m
}

TEST(OrbEpisode, ModelledLatencyIsReproducible) {
  for (const char* estimator : {"orb", "gf"}) {
    // the 2 m path and 5 s after the 1 s start: the reference then settles back onto the
    // path's end for 17 s, which only stands still
    const Experiment e = shortS1(estimator, "[[0, 0, 0], [2, 0, 0]]");
    const EpisodeOptions options{.progress = false, .stop_ns = fromSeconds(6.0)};
    const EpisodeRecord a = runEpisode(e, options);
    const EpisodeRecord b = runEpisode(e, options);
    ASSERT_GT(a.estimate.size(), 400u) << estimator;
    EXPECT_EQ(stableHash(io::toTum(a.estimate)), stableHash(io::toTum(b.estimate))) << estimator;
  }
}

/// The frames of `r` that handed a job to the mapping resource.
int mappingJobs(const EpisodeRecord& r) {
  return static_cast<int>(std::count_if(r.frames.begin(), r.frames.end(), [](const FrameTiming& t) {
    return t.mapping_start_ns >= 0;
  }));
}

TEST(OrbEpisode, AModelledMappingSpanHoldsTheMapNotTheFramesAndIsReproducible) {
  for (const char* estimator : {"orb", "gf"}) {
    auto experiment = [&](const std::string& latency) {
      return loadExperiment("default",
                            {std::string("estimator=") + estimator, "trajectory=s1",
                             "trajectory.waypoints=[[0, 0, 0], [2, 0, 0]]",
                             "estimator.start_duration_s=1", "latency=" + latency, "mode=closed"},
                            kConfigs);
    };
    // 30 ms of tracking and 200 ms of mapping per keyframe (6 frames at 30 Hz)
    const Experiment e = experiment("constant_30ms_mapping_200ms");
    const EpisodeOptions options{.progress = false, .stop_ns = fromSeconds(6.0)};
    const EpisodeRecord a = runEpisode(e, options);
    const EpisodeRecord b = runEpisode(e, options);
    EXPECT_TRUE(a.failure.empty()) << estimator << ": " << a.failure;
    ASSERT_GT(a.estimate.size(), 400u) << estimator;
    EXPECT_EQ(stableHash(io::toTum(a.estimate)), stableHash(io::toTum(b.estimate))) << estimator;
    EXPECT_EQ(latencyCsv(a.frames), latencyCsv(b.frames)) << estimator;
    // each keyframe's job spans 200 ms off the tracking path: every frame starts at its
    // capture, and no frame hands a job before the last one was committed
    TimeNs mapping_free = 0;
    for (const FrameTiming& t : a.frames) {
      if (t.start_ns < 0) continue;
      EXPECT_EQ(t.start_ns, t.capture_ns) << estimator << " frame " << t.frame;
      if (t.mapping_start_ns < 0) continue;
      EXPECT_EQ(t.mappingNs(), fromMilliseconds(200.0)) << estimator << " frame " << t.frame;
      EXPECT_EQ(t.mapping_start_ns, t.free_ns) << estimator << " frame " << t.frame;
      EXPECT_GE(t.start_ns, mapping_free) << estimator << " frame " << t.frame;
      mapping_free = t.mapping_end_ns;
    }
    // with no mapping span the map is updated before the next frame, which may make the
    // next keyframe at once: more keyframes than while a 200 ms job holds the map
    const int jobs = mappingJobs(a);
    const int jobs_at_once = mappingJobs(runEpisode(experiment("constant_30ms"), options));
    std::printf("%s: %d keyframe jobs with a 200 ms mapping span, %d with none\n", estimator, jobs,
                jobs_at_once);
    EXPECT_GE(jobs, 3) << estimator;
    EXPECT_GT(jobs_at_once, jobs) << estimator;
  }
}

TEST(OrbDataset, RealEurocFramesRunWithoutFailing) {
  const std::filesystem::path seq_dir =
      std::filesystem::path(CLBENCH_TEST_DATA_DIR) / "euroc-v1_01-head";
  if (!std::filesystem::exists(seq_dir / "mav0"))
    GTEST_SKIP() << "EuRoC sample not found at " << seq_dir;
  const io::EurocSequence seq = io::readEuroc(seq_dir);
  for (const char* estimator : {"orb", "gf"}) {
    const Experiment e = loadExperiment(
        "default", {std::string("estimator=") + estimator, "latency=constant_30ms"}, kConfigs);
    const EpisodeRecord r = runDatasetEpisode(seq, e, {.progress = false});
    EXPECT_TRUE(r.failure.empty()) << r.failure;
    ASSERT_GT(r.estimate.size(), 100u) << estimator;
    double moved = 0.0;
    for (const StampedPose& p : r.estimate) {
      ASSERT_TRUE(p.T_w_b.matrix().allFinite());
      moved =
          std::max(moved, (p.T_w_b.translation() - r.estimate.front().T_w_b.translation()).norm());
    }
    // the target on this nearly static stretch: under 2 cm (measured 6 mm since the
    // start takes the gyro bias from the resting IMU; 4.7 cm before, 0.7 m before levelling)
    std::printf("%s on the EuRoC head: %zu estimates, largest motion %.4f m\n", estimator,
                r.estimate.size(), moved);
    EXPECT_LT(moved, 0.02) << estimator;
  }
}

}  // namespace
}  // namespace clb::sim
