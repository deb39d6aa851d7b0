#include "clbench/sim/visual_pipeline.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"

namespace clb::sim {
namespace {

/// Runs `n` frames at 30 Hz through the pipeline in the scheduler's order: at one
/// instant, the capture comes before the start of the next frame.
std::vector<FrameTiming> simulate(FramePolicy policy, int queue_size, LatencyModel& model, int n,
                                  TimeNs ready_ns = 0, TimeNs total_ns = 0) {
  VisualPipeline pipeline(policy, queue_size);
  const RateSchedule camera(30.0);
  auto process = [&](TimeNs now) {
    if (const auto k = pipeline.startNext(now)) {
      pipeline.finish(model.spans(camera.at(*k), ready_ns, total_ns), model.transportNs());
    }
  };
  for (int k = 0; k < n;) {
    const TimeNs next_capture = camera.at(k);
    if (pipeline.hasWaiting() && pipeline.freeAtNs() < next_capture) {
      process(pipeline.freeAtNs());
    } else {
      pipeline.capture(k, next_capture);
      process(next_capture);
      ++k;
    }
  }
  return pipeline.timings();
}

LatencyParams constant(double ms, FramePolicy policy = FramePolicy::kLatest) {
  LatencyParams p;
  p.model = LatencyKind::kConstant;
  p.constant_ms = ms;
  p.frame_policy = policy;
  return p;
}

TEST(VisualPipeline, FastEstimatorProcessesEveryFrameAtCapture) {
  LatencyModel model(constant(10.0), RandomStreams(1));
  const auto t = simulate(FramePolicy::kLatest, 1, model, 30);
  for (const FrameTiming& f : t) {
    EXPECT_FALSE(f.dropped);
    EXPECT_EQ(f.start_ns, f.capture_ns);  // s_k = max(t_k, f_{k-1}) = t_k
    EXPECT_EQ(f.latencyNs(), 10 * kNsPerMs);
  }
}

TEST(VisualPipeline, LatestPolicyDropsStaleFrames) {
  // 50 ms per frame at 30 Hz (33.3 ms): frame 1 waits for frame 0; frame 2 arrives while
  // frame 1 runs and frame 3 arrives at 100 ms, the instant frame 1 ends: 2 is dropped
  LatencyModel model(constant(50.0), RandomStreams(1));
  const auto t = simulate(FramePolicy::kLatest, 1, model, 7);
  EXPECT_EQ(t[0].start_ns, 0);
  EXPECT_EQ(t[0].deliver_ns, 50 * kNsPerMs);
  EXPECT_EQ(t[1].start_ns, 50 * kNsPerMs);
  EXPECT_EQ(t[1].queueWaitNs(), 50 * kNsPerMs - 33'333'333);
  EXPECT_EQ(t[1].deliver_ns, 100 * kNsPerMs);
  EXPECT_TRUE(t[2].dropped);
  EXPECT_EQ(t[3].start_ns, 100 * kNsPerMs);
  EXPECT_EQ(t[3].latencyNs(), 50 * kNsPerMs);
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k].dropped || t[k - 1].dropped) continue;
    EXPECT_GE(t[k].start_ns, t[k - 1].free_ns);  // one resource
  }
}

TEST(VisualPipeline, QueuePolicyKeepsFramesUpToItsSize) {
  LatencyModel model(constant(50.0, FramePolicy::kQueue), RandomStreams(1));
  const auto t = simulate(FramePolicy::kQueue, 100, model, 30);
  int dropped = 0;
  for (const auto& f : t) dropped += f.dropped;
  EXPECT_EQ(dropped, 0);
  // processed back to back: the wait grows by 50 - 33.3 ms per frame
  EXPECT_EQ(t[10].start_ns, 10 * 50 * kNsPerMs);
  const auto small = simulate(FramePolicy::kQueue, 2, model, 30);
  dropped = 0;
  for (const auto& f : small) dropped += f.dropped;
  EXPECT_GT(dropped, 0);
}

TEST(VisualPipeline, LazyWorkDeliversEarlyButKeepsTheResourceBusy) {
  LatencyParams p;
  p.model = LatencyKind::kMeasured;
  p.cpu_scale = 2.0;
  p.transport_ms = 1.0;
  LatencyModel model(p, RandomStreams(1));
  // a pose ready after 10 ms CPU, the call ends after 40 ms CPU, on a computer 2x slower
  const auto t = simulate(FramePolicy::kLatest, 1, model, 4, 10 * kNsPerMs, 40 * kNsPerMs);
  EXPECT_EQ(t[0].deliver_ns, 21 * kNsPerMs);
  EXPECT_EQ(t[0].free_ns, 80 * kNsPerMs);
  EXPECT_TRUE(t[1].dropped);  // frame 2 (66.7 ms) replaced it before the resource was free
  EXPECT_EQ(t[2].start_ns, 80 * kNsPerMs);
  EXPECT_FALSE(model.deterministic());
}

TEST(LatencyModel, DistributionIsSeededWithTheRequestedMoments) {
  LatencyParams p;
  p.model = LatencyKind::kDistribution;
  p.mean_ms = 30.0;
  p.stddev_ms = 6.0;
  LatencyModel a(p, RandomStreams(4)), b(p, RandomStreams(4)), c(p, RandomStreams(5));
  double sum = 0, sum2 = 0;
  bool differs = false;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const TimeNs x = a.spans(i, 0, 0).ready_ns;
    EXPECT_EQ(x, b.spans(i, 0, 0).ready_ns);
    differs |= x != c.spans(i, 0, 0).ready_ns;
    const double ms = toSeconds(x) * 1e3;
    sum += ms;
    sum2 += ms * ms;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 30.0, 0.2);
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 6.0, 0.2);
}

TEST(LatencyModel, ReplayReproducesARecordedRun) {
  LatencyParams p;
  p.model = LatencyKind::kDistribution;
  p.mean_ms = 45.0;
  p.stddev_ms = 15.0;
  LatencyModel recorded_model(p, RandomStreams(8));
  const auto recorded = simulate(FramePolicy::kLatest, 1, recorded_model, 60);
  const auto path = std::filesystem::temp_directory_path() / "clbench_replay_test.csv";
  writeFileAtomic(path, latencyCsv(recorded));

  LatencyParams r;
  r.model = LatencyKind::kReplay;
  r.replay_file = path.string();
  LatencyModel replay(r, RandomStreams(999));
  const auto replayed = simulate(FramePolicy::kLatest, 1, replay, 60);
  EXPECT_EQ(latencyCsv(replayed), latencyCsv(recorded));
  std::filesystem::remove(path);

  r.replay_file = "/nonexistent/latency.csv";
  EXPECT_THROW({ LatencyModel missing(r, RandomStreams(1)); }, FileError);
}

TEST(LatencyModel, MappingSpansAreModelledMeasuredOrReplayed) {
  LatencyParams p;
  p.model = LatencyKind::kConstant;
  p.mapping_ms = 120.0;
  EXPECT_EQ(LatencyModel(p, RandomStreams(1)).mappingSpan(0, 5 * kNsPerMs), 120 * kNsPerMs);
  p.model = LatencyKind::kDistribution;
  EXPECT_EQ(LatencyModel(p, RandomStreams(1)).mappingSpan(0, 5 * kNsPerMs), 120 * kNsPerMs);
  p.model = LatencyKind::kMeasured;
  p.cpu_scale = 3.0;
  EXPECT_EQ(LatencyModel(p, RandomStreams(1)).mappingSpan(0, 5 * kNsPerMs), 15 * kNsPerMs);

  // a trace without the mapping columns (recorded before them) still replays the frames,
  // and a job asks for a span it does not have
  const auto path = std::filesystem::temp_directory_path() / "clbench_replay_no_mapping.csv";
  writeFileAtomic(path,
                  "frame,capture_ns,start_ns,deliver_ns,free_ns,dropped,queue_wait_ns,latency_ns,"
                  "compute_ready_ns,compute_busy_ns\n0,0,0,7,9,0,0,7,7,9\n");
  LatencyParams r;
  r.model = LatencyKind::kReplay;
  r.replay_file = path.string();
  LatencyModel old_trace(r, RandomStreams(1));
  EXPECT_EQ(old_trace.spans(0, 0, 0).busy_ns, 9);
  try {
    old_trace.mappingSpan(0, 0);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no mapping job"), std::string::npos) << e.what();
  }
  // a recorded job's span replays
  writeFileAtomic(path,
                  "frame,capture_ns,start_ns,deliver_ns,free_ns,dropped,queue_wait_ns,latency_ns,"
                  "compute_ready_ns,compute_busy_ns,mapping_start_ns,mapping_end_ns,"
                  "compute_mapping_ns\n0,0,0,7,9,0,0,7,7,9,9,40,31\n");
  EXPECT_EQ(LatencyModel(r, RandomStreams(1)).mappingSpan(0, 0), 31);
  std::filesystem::remove(path);
}

TEST(LatencyModel, ThreadCpuTimeAdvancesWithWork) {
  const TimeNs before = threadCpuTimeNs();
  volatile double x = 0;
  for (int i = 0; i < 2'000'000; ++i) x = x + std::sqrt(static_cast<double>(i));
  EXPECT_GT(threadCpuTimeNs(), before);
}

}  // namespace
}  // namespace clb::sim
