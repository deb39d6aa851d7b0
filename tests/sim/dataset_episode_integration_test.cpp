// The dataset runner on real and synthetic EuRoC data; export and read-back round trip; the CLI.
#include <gtest/gtest.h>

#include <sstream>

#include "clbench/core/files.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/io/trajectory_file.hpp"
#include "clbench/metrics/relative_error.hpp"
#include "clbench/render/image_io.hpp"
#include "clbench/sim/dataset_episode.hpp"
#include "common/cli_runner.hpp"

namespace clb::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kRealSequence = fs::path(CLBENCH_TEST_DATA_DIR) / "euroc-v1_01-head";

/// Records the size of the images it is given; stays at the origin.
class ImageSizes final : public estimation::Estimator {
 public:
  bool usesImages() const override { return true; }
  void initialize(const estimation::InitialState&) override {}
  void addImu(const sensors::ImuSample&) override {}
  estimation::VisualResult processFrame(const estimation::StereoFrame& f,
                                        estimation::ReadyMark&) override {
    if (f.images) image_sizes.emplace_back(f.images->left().width, f.images->right().height);
    return {.frame = f.index, .capture_ns = f.t_ns};
  }
  void deliver(const estimation::VisualResult&) override {}
  std::optional<estimation::Estimate> estimate(TimeNs t_ns) const override {
    return estimation::Estimate{.t_ns = t_ns};
  }
  estimation::EstimatorStatus status() const override {
    return estimation::EstimatorStatus::kTracking;
  }
  static inline std::vector<std::pair<int, int>> image_sizes;
};

TEST(DatasetEpisodeReal, ImageEstimatorsGetRectifiedPairs) {
  if (!fs::exists(kRealSequence / "mav0"))
    GTEST_SKIP() << "EuRoC sample not found at " << kRealSequence;
  estimation::EstimatorRegistry::instance().add(
      "test_image_sizes", "records the image sizes it is given (test)",
      [](const estimation::EstimatorContext&) { return std::make_unique<ImageSizes>(); });
  const io::EurocSequence seq = io::readEuroc(kRealSequence);
  ImageSizes::image_sizes.clear();
  const Experiment e =
      loadExperiment("default", {"latency=constant_60ms", "estimator.id=test_image_sizes"});
  const EpisodeRecord rec = runDatasetEpisode(seq, e, {.progress = false});
  // 20 Hz frames, 60 ms each, latest-frame policy: one frame per 60 ms of the 1.95 s span
  std::size_t processed = 0, dropped = 0;
  for (const FrameTiming& f : rec.frames) {
    processed += f.deliver_ns >= 0 ? 1 : 0;
    dropped += f.dropped ? 1 : 0;
  }
  EXPECT_EQ(ImageSizes::image_sizes.size(), processed);
  EXPECT_EQ(processed, 33u);
  EXPECT_EQ(processed + dropped, 39u);  // the last frame still waits when the sequence ends
  ASSERT_FALSE(ImageSizes::image_sizes.empty());
  EXPECT_EQ(ImageSizes::image_sizes[0], std::make_pair(752, 480));
  EXPECT_TRUE(rec.rendered);
}

TEST(DatasetExport, RoundTripGivesBackFramesImuAndCalibration) {
  const fs::path dir = fs::temp_directory_path() / ("clbench_export_" + std::to_string(::getpid()));
  // leave the start phase early so that the robot moves within the exported second
  const Experiment e = loadExperiment(
      "default",
      {"latency=constant_30ms", "estimator.id=delayed_truth", "estimator.start_duration_s=0.2"});
  const TimeNs stop_ns = fromSeconds(1.0);
  const EurocExport written = exportEpisodeAsEuroc(e, dir, stop_ns, false);
  // the same episode again, keeping what the scheduler produced
  std::vector<std::pair<TimeNs, std::uint64_t>> frames;
  std::vector<sensors::ImuSample> imu;
  EpisodeOptions options{.progress = false, .render_images = true, .stop_ns = stop_ns};
  options.on_frame = [&](const estimation::StereoFrame& f, const std::optional<SE3>&) {
    frames.emplace_back(
        f.t_ns, render::imageHash(f.images->left()) ^ (render::imageHash(f.images->right()) << 1));
  };
  options.on_imu = [&](const sensors::ImuSample& m) { imu.push_back(m); };
  runEpisode(e, options);

  const io::EurocSequence s = io::readEuroc(dir);
  ASSERT_EQ(s.cam0_images.size(), frames.size());
  EXPECT_EQ(written.frames, frames.size());
  EXPECT_GE(frames.size(), 30u);  // 30 Hz for 1 s
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(s.cam0_images[i].t_ns, frames[i].first);
    const std::uint64_t h = render::imageHash(io::readEurocImage(s, 0, i)) ^
                            (render::imageHash(io::readEurocImage(s, 1, i)) << 1);
    EXPECT_EQ(h, frames[i].second) << "frame " << i;
  }
  ASSERT_EQ(s.imu_samples.size(), imu.size());
  for (std::size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ(s.imu_samples[i].t_ns, imu[i].t_ns);
    EXPECT_EQ(s.imu_samples[i].gyro, imu[i].gyro);  // bit-exact through 17 digits
    EXPECT_EQ(s.imu_samples[i].accel, imu[i].accel);
  }
  // calibration: the experiment's own values
  EXPECT_TRUE(s.cam0.T_b_c.isApprox(e.robot.left_camera_mount.T_b_s(), 1e-15));
  EXPECT_TRUE(s.cam1.T_b_c.isApprox(e.robot.T_b_right_camera(), 1e-15));
  EXPECT_TRUE(s.imu.T_b_imu.isApprox(e.robot.imu_mount.T_b_s(), 1e-15));
  EXPECT_EQ(s.cam0.intrinsics, e.camera.intrinsics);
  EXPECT_EQ(s.cam1.distortion, e.camera.distortion_coeffs);
  EXPECT_EQ(s.cam0.width, e.camera.width);
  EXPECT_DOUBLE_EQ(s.cam0.rate_hz, e.camera.rate_hz);
  EXPECT_DOUBLE_EQ(s.imu.params.update_rate, e.imu.update_rate);
  EXPECT_DOUBLE_EQ(s.imu.params.accelerometer_noise_density, e.imu.accelerometer_noise_density);
  EXPECT_DOUBLE_EQ(s.imu.params.gyroscope_random_walk, e.imu.gyroscope_random_walk);
  // ground truth: the true pose at every frame
  ASSERT_TRUE(s.ground_truth.has_value());
  EXPECT_EQ(s.ground_truth->size(), written.ground_truth_poses);
  EXPECT_GT(metrics::travelledDistance(*s.ground_truth), 0.05);  // it moved

  // the exported sequence runs through `dataset run` and scores against its truth
  const auto r =
      testing::runCli("dataset run " + dir.string() +
                          " --estimator delayed_truth --latency constant_30ms --json --out " +
                          (dir.string() + "_run"),
                      testing::Stderr::kSeparate);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["ground_truth"], true);
  EXPECT_LT(summary["estimation"]["rmse_m"].get<double>(), 0.02) << summary["estimation"].dump();
  EXPECT_TRUE(fs::exists(fs::path(dir.string() + "_run") / "summary.json"));
  fs::remove_all(dir);
  fs::remove_all(dir.string() + "_run");
}

TEST(DatasetCli, ErrorsAreOneLineWithExitCodes) {
  const fs::path out =
      fs::temp_directory_path() / ("clbench_dataset_cli_" + std::to_string(::getpid()));
  const auto usage =
      testing::runCli("dataset run /nonexistent --out " + out.string(), testing::Stderr::kSeparate);
  EXPECT_EQ(usage.code, 2);  // --estimator missing
  const auto missing =
      testing::runCli("dataset run /nonexistent --estimator truth --out " + out.string(),
                      testing::Stderr::kSeparate);
  EXPECT_EQ(missing.code, 1);
  EXPECT_EQ(missing.err,
            "clbench: error: /nonexistent: not a EuRoC sequence (no mav0/cam0 folder)\n");
  if (!fs::exists(kRealSequence / "mav0"))
    GTEST_SKIP() << "EuRoC sample not found at " << kRealSequence;
  const auto no_truth = testing::runCli(
      "dataset run " + kRealSequence.string() + " --estimator truth --out " + out.string(),
      testing::Stderr::kSeparate);
  EXPECT_EQ(no_truth.code, 1);
  EXPECT_NE(no_truth.err.find("no ground truth"), std::string::npos) << no_truth.err;
  EXPECT_EQ(std::count(no_truth.err.begin(), no_truth.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(out));
}

/// A copy of the real head in `dir` that a test may damage: the csv and yaml files copied,
/// the images linked.
void copyRealSequence(const fs::path& dir) {
  fs::remove_all(dir);
  for (const char* sensor : {"cam0", "cam1", "imu0"}) {
    const fs::path from = kRealSequence / "mav0" / sensor, to = dir / "mav0" / sensor;
    fs::create_directories(to);
    for (const char* f : {"sensor.yaml", "data.csv"}) writeFileAtomic(to / f, readFile(from / f));
    if (!fs::exists(from / "data")) continue;
    fs::create_directories(to / "data");
    for (const fs::directory_entry& e : fs::directory_iterator(from / "data"))
      fs::create_symlink(e.path(), to / "data" / e.path().filename());
  }
}

TEST(DatasetCli, DamagedRecordingsAreFileErrorsBeforeTheEstimatorSeesThem) {
  if (!fs::exists(kRealSequence / "mav0"))
    GTEST_SKIP() << "EuRoC sample not found at " << kRealSequence;
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_dataset_damaged_" + std::to_string(::getpid()));
  const fs::path out = dir.string() + "_run";
  const std::string run = "dataset run " + dir.string() +
                          " --estimator msckf --latency constant_30ms --out " + out.string();
  // an image of the wrong size (msckf aborted on an internal check: exit 134)
  copyRealSequence(dir);
  const io::EurocSequence real = io::readEuroc(kRealSequence);
  const fs::path image = dir / "mav0" / "cam0" / "data" / real.cam0_images[0].filename;
  fs::remove(image);
  writeFileAtomic(
      image, render::encodePng(sensors::Image8{
                 .width = 640, .height = 480, .pixels = std::vector<std::uint8_t>(640 * 480, 90)}));
  const auto wrong_size = testing::runCli(run, testing::Stderr::kSeparate);
  EXPECT_EQ(wrong_size.code, 1) << wrong_size.err;
  EXPECT_EQ(wrong_size.err, "clbench: error: " + image.string() +
                                ": the image is 640x480 px, but the resolution in " +
                                (dir / "mav0" / "cam0" / "sensor.yaml").string() + " is 752x480\n");
  EXPECT_FALSE(fs::exists(out));
  // 1.5 s of IMU data missing (the run reported status ok, the estimate fell)
  copyRealSequence(dir);
  const fs::path imu_csv = dir / "mav0" / "imu0" / "data.csv";
  std::istringstream in(readFile(imu_csv));
  std::string line, kept;
  for (int number = 1; std::getline(in, line); ++number) {
    if (number <= 102 || number >= 402) kept += line + "\n";
  }
  writeFileAtomic(imu_csv, kept);
  const auto gap = testing::runCli(run, testing::Stderr::kSeparate);
  EXPECT_EQ(gap.code, 1) << gap.err;
  EXPECT_EQ(gap.err, "clbench: error: " + imu_csv.string() +
                         ": gap of 1.500 s between lines 102 and 103; the bound is 0.050 s (10 "
                         "periods of rate_hz 200 in imu0/sensor.yaml)\n");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
  fs::remove_all(out);
}

}  // namespace
}  // namespace clb::sim
