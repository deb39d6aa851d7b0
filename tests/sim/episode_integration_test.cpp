// Whole episodes: determinism, causality of the visual path, failures, open loop.
#include "clbench/sim/episode.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "clbench/core/files.hpp"
#include "clbench/core/random.hpp"
#include "clbench/estimation/baselines.hpp"
#include "clbench/estimation/estimator_registry.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/truth.hpp"
#include "clbench/io/tum.hpp"
#include "clbench/render/image_io.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kConfigs = fs::path(CLBENCH_SOURCE_DIR) / "configs";

Experiment experiment(std::vector<std::string> overrides = {}) {
  // a short path keeps each episode well under a second
  overrides.insert(overrides.begin(), "trajectory.waypoints=[[0, 0, 0], [4, 0, 0], [6, -2, -90]]");
  overrides.insert(overrides.begin(), "estimator.start_duration_s=2");
  return loadExperiment("default", overrides, kConfigs);
}

std::uint64_t hashOf(const std::string& s) { return stableHash(s); }

TEST(Episode, ModelledLatencyIsBitForBitReproducible) {
  for (const char* estimator : {"delayed_truth", "synthetic"}) {
    const Experiment e = experiment(
        {std::string("estimator=") + estimator, "latency=lognormal_30ms", "imu=mpu6000"});
    const EpisodeRecord a = runEpisode(e, {.progress = false});
    const EpisodeRecord b = runEpisode(e, {.progress = false});
    EXPECT_EQ(hashOf(withoutTiming(summarize(e, a)).dump()),
              hashOf(withoutTiming(summarize(e, b)).dump()));
    EXPECT_EQ(hashOf(io::toTum(a.actual)), hashOf(io::toTum(b.actual)));
    EXPECT_EQ(hashOf(io::toTum(a.estimate)), hashOf(io::toTum(b.estimate)));
    EXPECT_EQ(hashOf(latencyCsv(a.frames)), hashOf(latencyCsv(b.frames)));
    // a different seed changes the noise, so the bytes differ
    Experiment other = e;
    other.seed = e.seed + 1;
    EXPECT_NE(hashOf(io::toTum(runEpisode(other, {.progress = false}).estimate)),
              hashOf(io::toTum(a.estimate)));
  }
}

TEST(Episode, AMeasuredRunIsReproducedByReplayingItsTrace) {
  const Experiment measured = experiment({"latency=measured", "latency.cpu_scale=2000"});
  const EpisodeRecord a = runEpisode(measured, {.progress = false});
  const fs::path trace = fs::temp_directory_path() / "clbench_replay_episode.csv";
  writeFileAtomic(trace, latencyCsv(a.frames));
  const Experiment replay =
      experiment({"latency.model=replay", "latency.replay_file=" + trace.string()});
  const EpisodeRecord b = runEpisode(replay, {.progress = false});
  EXPECT_EQ(latencyCsv(b.frames), latencyCsv(a.frames));
  EXPECT_EQ(io::toTum(b.actual), io::toTum(a.actual));
  fs::remove(trace);
}

/// Records what it is given, to check causality from outside.
struct Observations {
  std::vector<std::pair<std::int64_t, TimeNs>>
      newest_imu_at_process;                                  // frame, newest IMU stamp seen
  std::vector<std::pair<TimeNs, int>> delivered_at_estimate;  // estimate time, frames delivered
};

class RecordingEstimator final : public estimation::Estimator, public estimation::TruthFeed {
 public:
  explicit RecordingEstimator(Observations* obs) : obs_(obs) {}
  bool usesImages() const override { return false; }
  void initialize(const estimation::InitialState& s) override { pose_ = s.T_w_b; }
  void addImu(const sensors::ImuSample& m) override { newest_imu_ = m.t_ns; }
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    obs_->newest_imu_at_process.emplace_back(f.index, newest_imu_);
    return {.frame = f.index,
            .capture_ns = f.t_ns,
            .has_pose = true,
            .T_w_b = takeCaptureTruth(f.index)};
  }
  void deliver(const estimation::VisualResult& r) override {
    ++delivered_;
    pose_ = r.T_w_b;
  }
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    obs_->delivered_at_estimate.emplace_back(t_ns, delivered_);
    return estimation::Estimate{t_ns, pose_, Vec3::Zero()};
  }
  estimation::EstimatorStatus status() const override {
    return estimation::EstimatorStatus::kTracking;
  }

 private:
  Observations* obs_;
  SE3 pose_ = SE3::Identity();
  TimeNs newest_imu_ = -1;
  int delivered_ = 0;
};

TEST(Episode, NothingFromAFrameIsUsedBeforeItsDeliveryAndNoFutureImuIsSeen) {
  static Observations obs;
  auto& registry = estimation::EstimatorRegistry::instance();
  if (!registry.contains("test_recorder")) {
    registry.add("test_recorder", "the true pose, recording what it sees (test)",
                 [](const estimation::EstimatorContext&) {
                   return std::make_unique<RecordingEstimator>(&obs);
                 });
  }
  for (const char* policy : {"latest", "queue"}) {
    obs = {};
    const Experiment e =
        experiment({"estimator.id=test_recorder", "latency=constant_60ms",
                    std::string("latency.frame_policy=") + policy, "latency.transport_ms=5"});
    const EpisodeRecord r = runEpisode(e, {.progress = false});
    ASSERT_FALSE(obs.newest_imu_at_process.empty());
    // processFrame saw only IMU samples stamped at or before its start
    for (const auto& [frame, newest] : obs.newest_imu_at_process) {
      const FrameTiming& t = r.frames[static_cast<std::size_t>(frame)];
      EXPECT_LE(newest, t.start_ns) << "frame " << frame;
      EXPECT_GT(newest, t.start_ns - 5 * kNsPerMs)
          << "frame " << frame;  // and all of them (200 Hz)
    }
    // at every controller tick, exactly the frames with f_k <= t have been delivered
    for (const auto& [t, delivered] : obs.delivered_at_estimate) {
      int due = 0;
      for (const FrameTiming& f : r.frames) due += f.deliver_ns >= 0 && f.deliver_ns <= t;
      EXPECT_EQ(delivered, due) << "at t = " << t;
    }
    for (const FrameTiming& f : r.frames) {
      if (f.deliver_ns >= 0) {
        EXPECT_EQ(f.deliver_ns, f.start_ns + 65 * kNsPerMs);
      }
    }
  }
}

/// Reads the right image of every frame it processes, and reports the true pose.
class RightImageReader final : public estimation::Estimator, public estimation::TruthFeed {
 public:
  bool usesImages() const override { return true; }
  void initialize(const estimation::InitialState& s) override { pose_ = s.T_w_b; }
  void addImu(const sensors::ImuSample&) override {}
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    right_pixels += f.images->right().pixels.size();
    return {.frame = f.index,
            .capture_ns = f.t_ns,
            .has_pose = true,
            .T_w_b = takeCaptureTruth(f.index)};
  }
  void deliver(const estimation::VisualResult& r) override { pose_ = r.T_w_b; }
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    return estimation::Estimate{t_ns, pose_, Vec3::Zero()};
  }
  estimation::EstimatorStatus status() const override {
    return estimation::EstimatorStatus::kTracking;
  }
  static inline std::size_t right_pixels = 0;

 private:
  SE3 pose_ = SE3::Identity();
};

TEST(Episode, ARightImageMadeOnDemandIsNotTheEstimatorsMeasuredTime) {
  auto& registry = estimation::EstimatorRegistry::instance();
  if (!registry.contains("test_right_reader")) {
    registry.add(
        "test_right_reader", "reads each right image (test)",
        [](const estimation::EstimatorContext&) { return std::make_unique<RightImageReader>(); });
  }
  RightImageReader::right_pixels = 0;
  const Experiment e = experiment({"estimator.id=test_right_reader", "latency=measured"});
  const EpisodeRecord r = runEpisode(e, {.progress = false, .profile = true});
  std::size_t processed = 0;
  TimeNs longest = 0;
  for (const FrameTiming& f : r.frames) {
    if (f.deliver_ns < 0) continue;
    ++processed;
    longest = std::max(longest, f.compute.busy_ns);
  }
  ASSERT_GT(processed, 30u);
  // every processed frame made its right image (a 752 x 480 render, some milliseconds of
  // CPU), and none of it is in the measured span of the call that asked for it
  EXPECT_EQ(RightImageReader::right_pixels, processed * 752 * 480);
  EXPECT_LT(longest, 1'000'000) << "ns";
  EXPECT_GT(r.profile.frames_s, 20 * r.profile.estimator_frame_s);
}

TEST(Episode, RenderThreadsChangeNoByte) {
  const Experiment e = experiment({"estimator=msckf", "latency=constant_30ms"});
  std::vector<std::uint64_t> one, three;
  auto run = [&](int threads, std::vector<std::uint64_t>& hashes) {
    EpisodeOptions options{.progress = false, .render_threads = threads};
    options.on_frame = [&](const estimation::StereoFrame& f, const std::optional<SE3>&) {
      hashes.push_back(render::imageHash(f.images->left()));
    };
    return runEpisode(e, options);
  };
  const EpisodeRecord a = run(1, one), b = run(3, three);
  ASSERT_GT(one.size(), 30u);
  EXPECT_EQ(one, three);
  EXPECT_EQ(hashOf(io::toTum(a.estimate)), hashOf(io::toTum(b.estimate)));
  EXPECT_EQ(hashOf(latencyCsv(a.frames)), hashOf(latencyCsv(b.frames)));
  EXPECT_EQ(hashOf(withoutTiming(summarize(e, a)).dump()),
            hashOf(withoutTiming(summarize(e, b)).dump()));
  EXPECT_THROW(runEpisode(e, {.progress = false, .render_threads = 0}), InvalidArgument);
}

TEST(Episode, ThePlannedEndIsKnownBeforeTheRun) {
  const Experiment e = experiment({"estimator=truth"});
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  EXPECT_EQ(plannedEndNs(e), r.planned_end_ns);
  EXPECT_EQ(r.end_ns, r.planned_end_ns);  // nothing ended it early
  EXPECT_GT(plannedEndNs(experiment({"estimator=truth", "estimator.start_duration_s=5"})),
            r.planned_end_ns);
}

TEST(Episode, StaleEstimatesAndFailuresAreRecordedNotThrown) {
  const Experiment e = experiment(
      {"estimator=synthetic", "estimator.drift_percent=400", "failure.max_tracking_rmse_m=0.5"});
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const nlohmann::json s = summarize(e, r);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_TRUE(s["failure"].is_string());
  const fs::path dir = fs::temp_directory_path() / "clbench_failed_run";
  writeRunDirectory(dir, e, r, s);
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  fs::remove_all(dir);
  EXPECT_THROW(runEpisode(experiment({"estimator.id=nope"}), {.progress = false}), ConfigError);
}

TEST(Episode, OpenLoopTracksTheTruthAndScoresTheEstimator) {
  const Experiment closed = experiment({"estimator=synthetic", "estimator.drift_percent=5"});
  const Experiment open =
      experiment({"estimator=synthetic", "estimator.drift_percent=5", "mode=open"});
  const nlohmann::json sc = summarize(closed, runEpisode(closed, {.progress = false}));
  const nlohmann::json so = summarize(open, runEpisode(open, {.progress = false}));
  // fed the truth, the robot tracks far better than when it steers by a drifting estimate
  EXPECT_LT(so["tracking"]["rmse_m"].get<double>(), 0.01);
  EXPECT_GT(sc["tracking"]["rmse_m"].get<double>(), 3 * so["tracking"]["rmse_m"].get<double>());
  EXPECT_GT(so["estimation"]["rmse_m"].get<double>(), 0.02);
  EXPECT_EQ(so["mode"], "open");
}

TEST(Episode, DelayCompensationMattersForLatePoses) {
  const Experiment on = experiment({"imu=mpu6000", "latency=constant_100ms"});
  Experiment off = on;
  off.estimator.as<estimation::DelayedTruthParams>().fusion.delay_compensation = false;
  const double rmse_on = summarize(on, runEpisode(on, {.progress = false})).tracking.rmse_m.value();
  const double rmse_off =
      summarize(off, runEpisode(off, {.progress = false})).tracking.rmse_m.value();
  EXPECT_GT(rmse_off, 5 * rmse_on);
}

TEST(Episode, SummaryCarriesTheDocumentedFields) {
  const Experiment e = experiment();
  const nlohmann::json s = summarize(e, runEpisode(e, {.progress = false}));
  for (const char* key : {"status", "failure", "trajectory", "speed_mps", "estimator", "imu",
                          "mode", "latency_model", "seed", "track_loss_ratio"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  for (const char* key : {"rmse_m", "max_m", "orientation_rmse_deg"})
    EXPECT_TRUE(s["tracking"].contains(key)) << key;
  for (const char* key : {"mean", "p50", "p95", "max"})
    EXPECT_TRUE(s["latency_ms"][key].is_number()) << key;
  for (const char* key : {"captured", "processed", "dropped"})
    EXPECT_TRUE(s["frames"].contains(key)) << key;
  for (const char* key : {"sim_s", "wall_s", "real_time_factor"})
    EXPECT_TRUE(s["timing"].contains(key)) << key;
  EXPECT_EQ(s["status"], "ok");
  EXPECT_DOUBLE_EQ(s["latency_ms"]["mean"].get<double>(), 30.0);
}

/// delayed_truth blinded for a while: from `blind_from_s` for `blind_s` its frames give no
/// pose and the status lost, so the fusion filter only propagates the IMU.
struct BlindParams {
  double blind_from_s = 5.0;
  double blind_s = 5.0;
  void visit(config::Visitor& v) {
    v.field("blind_from_s", blind_from_s, {.unit = "s"});
    v.field("blind_s", blind_s, {.unit = "s"});
  }
};

class BlindedTruth final : public estimation::FusedPoseEstimator, public estimation::TruthFeed {
 public:
  BlindedTruth(const estimation::EstimatorContext& context, const BlindParams& p)
      : FusedPoseEstimator(context, estimation::FusionParams{}),
        from_ns_(fromSeconds(p.blind_from_s)),
        to_ns_(fromSeconds(p.blind_from_s + p.blind_s)) {}
  bool usesImages() const override { return false; }

 protected:
  std::optional<SE3> measure(const estimation::StereoFrame& f, estimation::ReadyMark&) override {
    const SE3 T_w_b = takeCaptureTruth(f.index);
    if (f.t_ns < from_ns_ || f.t_ns >= to_ns_) return T_w_b;
    reportStatus(estimation::EstimatorStatus::kLost);
    return std::nullopt;
  }

 private:
  TimeNs from_ns_, to_ns_;
};

/// A straight 12 m path at 1 m/s from 2 s, the estimator blinded from 5 s for `blind_s`.
Experiment blinded(double blind_s, std::vector<std::string> overrides = {}) {
  auto& registry = estimation::EstimatorRegistry::instance();
  if (!registry.contains("test_blinded")) {
    registry.add<BlindParams>("test_blinded", "delayed_truth, blinded for a while (test)",
                              [](const estimation::EstimatorContext& c, const BlindParams& p) {
                                return std::make_unique<BlindedTruth>(c, p);
                              });
  }
  overrides.insert(overrides.begin(),
                   "estimator={id: test_blinded, start_duration_s: 2, blind_from_s: 5, blind_s: " +
                       std::to_string(blind_s) + "}");
  overrides.insert(overrides.begin(), "trajectory.waypoints=[[0, 0, 0], [12, 0, 0]]");
  return loadExperiment("default", overrides, kConfigs);
}

/// The distance along x, of the first pose at or after `from_s` to the first at or after
/// `to_s` (the paths run along x in the start frame, along -x in the world).
double travelled(const Trajectory& t, double from_s, double to_s) {
  auto at = [&](double s) {
    const auto it = std::find_if(t.begin(), t.end(),
                                 [&](const StampedPose& p) { return p.t_ns >= fromSeconds(s); });
    EXPECT_NE(it, t.end()) << s << " s";
    return it == t.end() ? Vec3::Zero().eval() : it->T_w_b.translation();
  };
  return (at(to_s) - at(from_s)).norm();
}

TEST(Episode, DeadReckoningKeepsTheRobotMovingThroughAFiveSecondBlindness) {
  const Experiment e = blinded(5.0);
  ASSERT_EQ(e.on_loss, LossPolicy::kDeadReckon);  // the default
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const Summary s = summarize(e, r);
  EXPECT_EQ(s.status, "ok") << s.failure.value_or("");
  const double desired = travelled(r.desired, 5.1, 10.0);
  EXPECT_GT(desired, 4.0);
  EXPECT_GT(travelled(r.actual, 5.1, 10.0), 0.9 * desired);
  EXPECT_LT(s.tracking.rmse_m.value(), 0.3);
  ASSERT_TRUE(s.loss.has_value());
  EXPECT_EQ(s.loss->count, 1);
  // lost from the delivery of the first blind frame to that of the first seeing one
  EXPECT_NEAR(s.loss->lost_s, 5.0, 0.05);
  EXPECT_DOUBLE_EQ(s.loss->longest_s, s.loss->lost_s);
  EXPECT_DOUBLE_EQ(s.loss->dead_reckoned_s, s.loss->lost_s);
  // dead reckoning keeps the run deterministic
  const EpisodeRecord again = runEpisode(e, {.progress = false});
  EXPECT_EQ(hashOf(io::toTum(again.actual)), hashOf(io::toTum(r.actual)));
  EXPECT_EQ(hashOf(io::toTum(again.estimate)), hashOf(io::toTum(r.estimate)));
  EXPECT_EQ(again.loss, r.loss);
  // the loss is no valid-estimate time
  EXPECT_NEAR(s.track_loss_ratio,
              s.loss->lost_s / toSeconds(r.planned_end_ns - r.trajectory_start_ns), 0.01);
}

TEST(Episode, StopOnLossStopsTheRobotWhileBlind) {
  const Experiment dead_reckon = blinded(5.0);
  const Experiment e = blinded(5.0, {"on_loss=stop"});
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const Summary s = summarize(e, r);
  EXPECT_LT(travelled(r.actual, 5.5, 10.0), 0.2);
  ASSERT_TRUE(s.loss.has_value());
  EXPECT_EQ(s.loss->count, 1);
  EXPECT_NEAR(s.loss->lost_s, 5.0, 0.05);
  EXPECT_EQ(s.loss->dead_reckoned_s, 0.0);
  // left behind, the robot tracks far worse than the one that dead-reckoned
  const Summary moving = summarize(dead_reckon, runEpisode(dead_reckon, {.progress = false}));
  EXPECT_GT(s.tracking.rmse_m.value(), 5 * moving.tracking.rmse_m.value());
}

TEST(Episode, ABlindnessLongerThanTheBoundIsANavigationFailure) {
  const Experiment e = blinded(30.0, {"failure.max_dead_reckon_s=3"});
  const EpisodeRecord r = runEpisode(e, {.progress = false});
  const Summary s = summarize(e, r);
  EXPECT_EQ(s.status, "failed");
  EXPECT_EQ(s.failure.value_or("").rfind("navigation failure: dead reckoning for more than 3.000 s "
                                         "(lost since 5.0",
                                         0),
            0u)
      << s.failure.value_or("");
  // it ended at the first tick after the bound, the robot still on the move
  EXPECT_NEAR(toSeconds(r.end_ns), 8.04, 0.03);
  EXPECT_GT(travelled(r.actual, 5.1, 8.0), 2.0);
  ASSERT_TRUE(s.loss.has_value());
  EXPECT_EQ(s.loss->count, 1);
  EXPECT_NEAR(s.loss->dead_reckoned_s, 3.0, 0.02);
}

}  // namespace
}  // namespace clb::sim
