#include "clbench/sim/dataset_episode.hpp"

#include <gtest/gtest.h>

#include "clbench/core/error.hpp"
#include "clbench/core/random.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/run_directory.hpp"

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kRealSequence = fs::path(CLBENCH_TEST_DATA_DIR) / "euroc-v1_01-head";

/// A tiny synthetic sequence: 2 s straight at 1 m/s along x, 20 Hz stereo (8x4 px),
/// 200 Hz IMU consistent with the motion, ground truth at 100 Hz.
io::EurocSequence syntheticSequence(const fs::path& dir, double gravity) {
  io::EurocCamera cam0, cam1;
  cam0.width = cam1.width = 8;
  cam0.height = cam1.height = 4;
  cam0.intrinsics = cam1.intrinsics = Eigen::Vector4d(5, 5, 3.5, 1.5);
  cam1.T_b_c = makeSE3(Mat3::Identity(), Vec3(0.1, 0, 0));
  io::EurocWriter writer(dir, cam0, cam1, io::EurocImu{});
  const TimeNs t0 = 1'000'000'000'000LL;
  sensors::StereoImages img;
  img.left = img.right =
      sensors::Image8{.width = 8, .height = 4, .pixels = std::vector<std::uint8_t>(32, 100)};
  for (int i = 0; i <= 40; ++i) writer.addFrame(t0 + i * 50'000'000LL, img);
  for (int i = 0; i <= 400; ++i)
    writer.addImu({t0 + i * 5'000'000LL, Vec3::Zero(), Vec3(0, 0, gravity)});
  Trajectory truth;
  for (int i = 0; i <= 200; ++i) {
    const TimeNs t = t0 + i * 10'000'000LL;
    truth.push_back({t, makeSE3(Mat3::Identity(), Vec3(toSeconds(t - t0), 0.5, 0.0))});
  }
  writer.finish(truth);
  return io::readEuroc(dir);
}

Experiment experimentWith(const std::string& estimator, const std::string& latency) {
  return loadExperiment("default", {"latency=" + latency, "estimator.id=" + estimator});
}

class DatasetEpisode : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("clbench_dataset_" + std::to_string(::getpid()));
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DatasetEpisode, TruthBaselinesAreScoredAgainstGroundTruth) {
  const Experiment truth_exp = experimentWith("truth", "constant_0ms");
  const io::EurocSequence seq = syntheticSequence(dir_, truth_exp.robot.gravity);
  const EpisodeRecord truth_run = runDatasetEpisode(seq, truth_exp, {.progress = false});
  const nlohmann::json truth_summary = summarizeDataset(seq, truth_exp, truth_run);
  EXPECT_EQ(truth_summary["mode"], "dataset");
  EXPECT_EQ(truth_summary["ground_truth"], true);
  EXPECT_EQ(truth_summary["frames"]["captured"], 41);
  EXPECT_LT(truth_summary["estimation"]["rmse_m"].get<double>(), 1e-12);
  EXPECT_GT(truth_summary["estimation"]["pairs"].get<int>(), 50);

  const Experiment delayed = experimentWith("delayed_truth", "constant_30ms");
  const EpisodeRecord run = runDatasetEpisode(seq, delayed, {.progress = false});
  const nlohmann::json s = summarizeDataset(seq, delayed, run);
  EXPECT_EQ(s["status"], "ok") << s.dump();
  EXPECT_EQ(s["latency_model"], "constant");
  EXPECT_NEAR(s["latency_ms"]["mean"].get<double>(), 30.0, 1e-9);
  EXPECT_EQ(s["frames"]["processed"], 41);
  // the IMU is consistent with the motion, so fusing delayed poses loses little
  EXPECT_LT(s["estimation"]["rmse_m"].get<double>(), 0.01) << s["estimation"].dump();
  EXPECT_LT(s["track_loss_ratio"].get<double>(), 0.05);
  // deterministic with a modelled latency
  const nlohmann::json again =
      summarizeDataset(seq, delayed, runDatasetEpisode(seq, delayed, {.progress = false}));
  EXPECT_EQ(withoutTiming(again).dump(), withoutTiming(s).dump());

  // the run directory is the one `clbench run` writes
  writeRunDirectory(dir_ / "run", datasetExperiment(seq, delayed), run, s);
  for (const char* f :
       {"config.yaml", "summary.json", "actual.tum", "estimate.tum", "latency.csv", "events.log"}) {
    EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << f;
  }
}

/// An estimator that uses neither truth nor images: it stays at the origin.
class StayPut final : public estimation::Estimator {
 public:
  bool usesImages() const override { return false; }
  void initialize(const estimation::InitialState&) override {}
  void addImu(const sensors::ImuSample&) override {}
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    return {.frame = f.index, .capture_ns = f.t_ns};
  }
  void deliver(const estimation::VisualResult&) override {}
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    return estimation::Estimate{.t_ns = t_ns};
  }
  estimation::EstimatorStatus status() const override {
    return estimation::EstimatorStatus::kTracking;
  }
};

void registerTestEstimators() {
  auto& registry = estimation::EstimatorRegistry::instance();
  if (!registry.contains("test_stay_put")) {
    registry.add("test_stay_put", "stays where it starts (test)",
                 [](const estimation::EstimatorContext&) { return std::make_unique<StayPut>(); });
  }
}

TEST(RestingStart, TurnsTheRestingSpecificForceToWorldUpAndTakesTheMeanRateAsGyroBias) {
  // the body is pitched 30 deg and rolled -20 deg; the IMU sits rotated 90 deg about x in it
  const Mat3 R_w_b = (Eigen::AngleAxisd(degToRad(30), Vec3::UnitY()) *
                      Eigen::AngleAxisd(degToRad(-20), Vec3::UnitX()))
                         .toRotationMatrix();
  const SE3 T_b_imu =
      makeSE3(Eigen::AngleAxisd(degToRad(90), Vec3::UnitX()).toRotationMatrix(), Vec3(0.1, 0, 0));
  const Vec3 f_imu = (R_w_b * T_b_imu.linear()).transpose() * Vec3(0, 0, 9.81);
  std::vector<sensors::ImuSample> samples;
  Rng rng(5);
  for (int i = 0; i < 200; ++i) {
    samples.push_back({i * 5'000'000LL, Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 1e-3,
                       f_imu + Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.02});
  }
  const std::optional<RestingStart> rest = restingStart(samples, T_b_imu, 0, 500'000'000, 9.81);
  ASSERT_TRUE(rest);
  const Mat3& R = rest->R_w_b;
  // gravity is right: the levelled body's up is the true body's up
  EXPECT_LT(radToDeg(std::acos(
                std::clamp((R * R_w_b.transpose() * Vec3::UnitZ()).dot(Vec3::UnitZ()), -1.0, 1.0))),
            0.05);
  EXPECT_NEAR((R * T_b_imu.linear() * f_imu).normalized().z(), 1.0, 1e-6);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);

  // not at rest: turning, or accelerating
  std::vector<sensors::ImuSample> turning = samples, pushed = samples;
  for (auto& m : turning) m.gyro = Vec3(0, 0, 0.3);
  for (auto& m : pushed) m.accel *= 1.1;             // accelerating upwards at 1 m/s^2
  std::vector<sensors::ImuSample> biased = samples;  // a gyro bias of 0.08 rad/s is not motion
  for (auto& m : biased) m.gyro += Vec3(0, 0.02, 0.08);
  const std::optional<RestingStart> biased_rest =
      restingStart(biased, T_b_imu, 0, 500'000'000, 9.81);
  ASSERT_TRUE(biased_rest);
  // the bias is the mean rate, in the IMU frame (200 samples of 1e-3 rad/s noise: 7e-5)
  EXPECT_LT((biased_rest->gyro_bias - Vec3(0, 0.02, 0.08)).norm(), 3e-4);
  EXPECT_LT(rest->gyro_bias.norm(), 3e-4);
  std::vector<sensors::ImuSample> shaken = samples;  // vibration averages out
  for (std::size_t i = 0; i < shaken.size(); ++i) shaken[i].accel += Vec3(i % 2 ? 1.5 : -1.5, 0, 0);
  EXPECT_TRUE(restingStart(shaken, T_b_imu, 0, 500'000'000, 9.81));
  EXPECT_FALSE(restingStart(turning, T_b_imu, 0, 500'000'000, 9.81));
  EXPECT_FALSE(restingStart(pushed, T_b_imu, 0, 500'000'000, 9.81));
  // too few samples in the window
  EXPECT_FALSE(restingStart(samples, T_b_imu, 990'000'000, 500'000'000, 9.81));
}

TEST(DatasetEpisodeReal, WithoutGroundTruthRunsAndSaysSo) {
  if (!fs::exists(kRealSequence / "mav0"))
    GTEST_SKIP() << "EuRoC sample not found at " << kRealSequence;
  registerTestEstimators();
  const io::EurocSequence seq = io::readEuroc(kRealSequence);
  const Experiment e = experimentWith("test_stay_put", "constant_30ms");
  const EpisodeRecord rec = runDatasetEpisode(seq, e, {.progress = false});
  const nlohmann::json s = summarizeDataset(seq, e, rec);
  EXPECT_EQ(s["ground_truth"], false);
  EXPECT_EQ(s["estimation"]["note"], "no ground truth");
  EXPECT_TRUE(s["estimation"]["rmse_m"].is_null());
  EXPECT_EQ(s["frames"]["captured"], 40);
  EXPECT_TRUE(rec.actual.empty());
  EXPECT_FALSE(rec.estimate.empty());

  // a baseline needs the truth
  try {
    runDatasetEpisode(seq, experimentWith("delayed_truth", "constant_30ms"), {.progress = false});
    ADD_FAILURE() << "no error";
  } catch (const FileError& err) {
    EXPECT_NE(std::string(err.what()).find("no ground truth"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace clb::sim
