#include "clbench/io/euroc.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>
#include <opencv2/features2d.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/render/image_io.hpp"

namespace clb::io {
namespace {
namespace fs = std::filesystem;

const fs::path kRealSequence = fs::path(CLBENCH_TEST_DATA_DIR) / "euroc-v1_01-head";

#define SKIP_WITHOUT_REAL_DATA()                                  \
  if (!fs::exists(kRealSequence / "mav0")) {                      \
    GTEST_SKIP() << "EuRoC sample not found at " << kRealSequence \
                 << " (see ../shared/data/README)";               \
  }

TEST(Euroc, ReadsTheRealSequence) {
  SKIP_WITHOUT_REAL_DATA();
  const EurocSequence s = readEuroc(kRealSequence);
  EXPECT_EQ(s.mav0, kRealSequence / "mav0");
  ASSERT_EQ(s.cam0_images.size(), 40u);
  EXPECT_EQ(s.cam0_images[0].t_ns, 1403715273262142976);
  EXPECT_EQ(s.cam0_images[0].filename, "1403715273262142976.png");
  EXPECT_EQ(s.imu_samples.size(), 411u);
  EXPECT_EQ(s.imu_samples[0].t_ns, 1403715273262142976);
  EXPECT_NEAR(s.imu_samples[0].accel.x(), 9.0874956666666655, 1e-12);
  EXPECT_NEAR(s.imu_samples[0].gyro.z(), 0.07749261878854824, 1e-15);
  EXPECT_FALSE(s.ground_truth.has_value());
  // cam0 sensor.yaml
  EXPECT_EQ(s.cam0.width, 752);
  EXPECT_EQ(s.cam0.height, 480);
  EXPECT_DOUBLE_EQ(s.cam0.rate_hz, 20.0);
  EXPECT_DOUBLE_EQ(s.cam0.intrinsics[0], 458.654);
  EXPECT_DOUBLE_EQ(s.cam0.distortion[0], -0.28340811);
  EXPECT_NEAR(s.cam0.T_b_c.translation().x(), -0.0216401454975, 1e-13);
  EXPECT_NEAR(s.cam0.T_b_c.linear()(0, 1), -0.999880929698, 1e-6);
  // the stereo baseline of the VI-sensor is about 11 cm
  EXPECT_NEAR((s.cam1.T_b_c.translation() - s.cam0.T_b_c.translation()).norm(), 0.110, 0.002);
  EXPECT_DOUBLE_EQ(s.imu.params.update_rate, 200.0);
  EXPECT_DOUBLE_EQ(s.imu.params.gyroscope_noise_density, 1.6968e-04);
  EXPECT_TRUE(s.imu.T_b_imu.isApprox(SE3::Identity()));
  const sensors::Image8 img = readEurocImage(s, 1, 39);
  EXPECT_EQ(img.width, 752);
  EXPECT_EQ(img.height, 480);
}

/// Row offsets (right minus left) of ORB matches between two images.
std::vector<double> matchedRowOffsets(const sensors::Image8& left, const sensors::Image8& right) {
  auto mat = [](const sensors::Image8& i) {
    return cv::Mat(i.height, i.width, CV_8UC1, const_cast<std::uint8_t*>(i.pixels.data()));
  };
  cv::Ptr<cv::ORB> orb = cv::ORB::create(800);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  orb->detectAndCompute(mat(left), cv::noArray(), kl, dl);
  orb->detectAndCompute(mat(right), cv::noArray(), kr, dr);
  std::vector<cv::DMatch> matches;
  cv::BFMatcher(cv::NORM_HAMMING, true).match(dl, dr, matches);
  std::vector<double> dy;
  for (const cv::DMatch& m : matches) {
    const cv::Point2f a = kl[static_cast<std::size_t>(m.queryIdx)].pt,
                      b = kr[static_cast<std::size_t>(m.trainIdx)].pt;
    // plausible stereo matches only: the point appears further left in the right image
    if (m.distance < 40 && a.x - b.x > 0 && a.x - b.x < 150) dy.push_back(b.y - a.y);
  }
  return dy;
}

double medianAbs(std::vector<double> v) {
  for (double& x : v) x = std::abs(x);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(Euroc, RectifiedRowsOfTheRealPairAgree) {
  SKIP_WITHOUT_REAL_DATA();
  const EurocSequence s = readEuroc(kRealSequence);
  const StereoRectifier rectifier(s.cam0, s.cam1);
  const sensors::CameraParams& cam = rectifier.rectifiedCamera();
  EXPECT_NEAR(cam.baseline, 0.110, 0.002);
  EXPECT_EQ(cam.distortion_coeffs, Eigen::Vector4d::Zero());
  std::vector<double> raw_dy, rect_dy;
  for (std::size_t i : {0u, 20u, 39u}) {
    const sensors::Image8 l = readEurocImage(s, 0, i), r = readEurocImage(s, 1, i);
    const auto a = matchedRowOffsets(l, r);
    const auto b = matchedRowOffsets(rectifier.rectify(l, 0), rectifier.rectify(r, 1));
    raw_dy.insert(raw_dy.end(), a.begin(), a.end());
    rect_dy.insert(rect_dy.end(), b.begin(), b.end());
  }
  ASSERT_GT(rect_dy.size(), 100u);
  std::cout << "[ measured ] " << rect_dy.size() << " matches, median |dy| rectified "
            << medianAbs(rect_dy) << " px, raw " << medianAbs(raw_dy) << " px\n";
  EXPECT_LT(medianAbs(rect_dy), 0.5) << "raw median |dy| " << medianAbs(raw_dy);
  EXPECT_GT(medianAbs(raw_dy), 2.0 * medianAbs(rect_dy));
  // the rectified left camera is the raw one rotated (same centre)
  EXPECT_LT((rectifier.T_b_rectified_left().translation() - s.cam0.T_b_c.translation()).norm(),
            1e-12);
}

TEST(Euroc, SensorYamlRoundTripsAndBadFilesNameTheProblem) {
  EurocCamera c;
  c.T_b_c = makeSE3(expSO3(Vec3(0.1, -0.2, 1.5)), Vec3(0.1, 0.2, -0.3));
  c.rate_hz = 30.0;
  c.width = 640;
  c.height = 400;
  c.intrinsics = {400.5, 401.25, 320.1, 199.9};
  c.distortion = {-0.2, 0.05, 1e-4, -2e-5};
  const EurocCamera back = parseEurocCameraYaml(eurocCameraYaml(c), "cam.yaml");
  EXPECT_TRUE(back.T_b_c.isApprox(c.T_b_c, 1e-15));
  EXPECT_EQ(back.intrinsics, c.intrinsics);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.width, 640);
  EXPECT_DOUBLE_EQ(back.rate_hz, 30.0);

  EurocImu imu;
  imu.params.update_rate = 400;
  imu.params.gyroscope_random_walk = 1.25e-5;
  const EurocImu imu_back = parseEurocImuYaml(eurocImuYaml(imu), "imu.yaml");
  EXPECT_DOUBLE_EQ(imu_back.params.update_rate, 400);
  EXPECT_DOUBLE_EQ(imu_back.params.gyroscope_random_walk, 1.25e-5);

  auto error = [](const std::string& text) {
    try {
      parseEurocCameraYaml(text, "cam.yaml");
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string text = eurocCameraYaml(c);
  std::string cut = text;
  cut.erase(cut.find("intrinsics"),
            cut.find('\n', cut.find("intrinsics")) - cut.find("intrinsics"));
  EXPECT_EQ(error(cut), "cam.yaml: missing field 'intrinsics'");
  std::string bad = text;
  bad.replace(bad.find("rate_hz: 30"), 11, "rate_hz: [1");
  EXPECT_NE(error(bad).find("cam.yaml: line"), std::string::npos) << error(bad);
  bad = text;
  bad.replace(bad.find("radial-tangential"), 17, "equidistant");
  EXPECT_EQ(error(bad), "cam.yaml: distortion_model must be 'radial-tangential'");
}

TEST(Euroc, CorruptedSensorYamlNeverCrashes) {
  const std::string seed = eurocCameraYaml(EurocCamera{});
  const char alphabet[] = "0123456789.,-[]{}:# \n'\"%&*!|>";
  std::uint64_t state = 99;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 33;
  };
  int rejected = 0;
  for (int round = 0; round < 1500; ++round) {
    std::string text = seed;
    for (int k = 0; k < 1 + static_cast<int>(next() % 3); ++k) {
      const std::size_t at = next() % text.size();
      if (next() % 2) {
        text[at] = alphabet[next() % (sizeof alphabet - 1)];
      } else {
        text.erase(at, 1 + next() % 10);
      }
    }
    try {
      parseEurocCameraYaml(text, "fuzz.yaml");
    } catch (const FileError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 100);
}

TEST(Euroc, WrittenSequenceReadsBack) {
  const fs::path dir =
      fs::temp_directory_path() / ("clbench_euroc_write_" + std::to_string(::getpid()));
  EurocCamera cam0, cam1;
  cam1.T_b_c = makeSE3(Mat3::Identity(), Vec3(0.11, 0, 0));
  cam0.width = cam1.width = 8;
  cam0.height = cam1.height = 4;
  EurocImu imu;
  imu.params.update_rate = 100;
  EurocWriter writer(dir, cam0, cam1, imu);
  std::vector<sensors::StereoImages> frames;
  Trajectory truth;
  for (int i = 0; i < 3; ++i) {
    sensors::StereoImages img;
    for (sensors::Image8* im : {&img.left, &img.right}) {
      *im = sensors::Image8{.width = 8, .height = 4, .pixels = std::vector<std::uint8_t>(32)};
      for (std::size_t p = 0; p < 32; ++p)
        im->pixels[p] = static_cast<std::uint8_t>(p * 7 + i + (im == &img.right));
    }
    frames.push_back(img);
    writer.addFrame(1000 + i * 50'000'000LL, img);
    truth.push_back({1000 + i * 50'000'000LL, makeSE3(expSO3(Vec3(0, 0, 0.1 * i)), Vec3(i, 0, 0))});
  }
  std::vector<sensors::ImuSample> samples;
  for (int i = 0; i < 10; ++i)
    samples.push_back({1000 + i * 10'000'000LL, Vec3(0.1, 0.2, i), Vec3(0, 1e-17, 9.81)});
  for (const auto& m : samples) writer.addImu(m);
  writer.finish(truth);
  const EurocSequence s = readEuroc(dir);
  ASSERT_EQ(s.cam0_images.size(), 3u);
  EXPECT_EQ(s.cam1_images[2].t_ns, 1000 + 2 * 50'000'000LL);
  EXPECT_EQ(readEurocImage(s, 1, 2).pixels, frames[2].right.pixels);
  EXPECT_EQ(readEurocImage(s, 0, 0).pixels, frames[0].left.pixels);
  ASSERT_EQ(s.imu_samples.size(), 10u);
  EXPECT_EQ(s.imu_samples[9].gyro, samples[9].gyro);  // exact: 17 digits
  EXPECT_EQ(s.imu_samples[9].accel, samples[9].accel);
  EXPECT_TRUE(s.cam1.T_b_c.isApprox(cam1.T_b_c, 1e-15));
  EXPECT_DOUBLE_EQ(s.imu.params.update_rate, 100);
  ASSERT_TRUE(s.ground_truth.has_value());
  EXPECT_TRUE(s.ground_truth->at(2).T_w_b.isApprox(truth[2].T_w_b, 1e-8));
  fs::remove_all(dir);
}

/// A small valid sequence: 2 s of 20 Hz stereo (8x4 px, stamps kT0 + 50 ms k) and 200 Hz
/// IMU (kT0 + 5 ms k, k = 0..400: sample k on line k + 2 of imu0/data.csv), no ground truth.
constexpr TimeNs kT0 = 1'000'000'000'000LL;

class DamagedEuroc : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("clbench_euroc_damaged_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    EurocCamera cam0, cam1;
    cam0.width = cam1.width = 8;
    cam0.height = cam1.height = 4;
    cam1.T_b_c = makeSE3(Mat3::Identity(), Vec3(0.11, 0, 0));
    EurocImu imu;
    imu.params.update_rate = 200;
    EurocWriter writer(dir_, cam0, cam1, imu);
    sensors::StereoImages img;
    img.left = img.right =
        sensors::Image8{.width = 8, .height = 4, .pixels = std::vector<std::uint8_t>(32, 100)};
    for (int i = 0; i <= 40; ++i) writer.addFrame(kT0 + i * 50'000'000LL, img);
    for (int i = 0; i <= 400; ++i)
      writer.addImu({kT0 + i * 5'000'000LL, Vec3::Zero(), Vec3(0, 0, 9.81)});
    writer.finish({});
    imu_csv_ = dir_ / "mav0" / "imu0" / "data.csv";
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Rewrites imu0/data.csv with the header and the samples k for which keep(k).
  template <class Keep>
  void keepImuSamples(Keep keep) {
    std::istringstream in(readFile(imu_csv_));
    std::string line, out;
    std::getline(in, line);
    out = line + "\n";
    for (int k = 0; std::getline(in, line); ++k) {
      if (keep(k)) out += line + "\n";
    }
    writeFileAtomic(imu_csv_, out);
  }
  /// readEuroc's error, or "no error".
  std::string readError() const {
    try {
      readEuroc(dir_);
    } catch (const FileError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_, imu_csv_;
};

TEST_F(DamagedEuroc, TheUndamagedSequenceReads) { EXPECT_EQ(readError(), "no error"); }

TEST_F(DamagedEuroc, EmptyOrHeaderOnlyImuFileIsRefused) {
  writeFileAtomic(imu_csv_, "");
  EXPECT_EQ(readError(), imu_csv_.string() + ": no IMU samples (the file has no data lines)");
  writeFileAtomic(imu_csv_, "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1]\n");
  EXPECT_EQ(readError(), imu_csv_.string() + ": no IMU samples (the file has no data lines)");
}

TEST_F(DamagedEuroc, DirectoryInPlaceOfADataFileIsRefused) {
  fs::remove(imu_csv_);
  fs::create_directory(imu_csv_);
  EXPECT_EQ(readError(), imu_csv_.string() + ": is a directory, not a file");
  const fs::path cam1_csv = dir_ / "mav0" / "cam1" / "data.csv";
  fs::remove(cam1_csv);
  fs::create_directory(cam1_csv);
  EXPECT_EQ(readError(), cam1_csv.string() + ": is a directory, not a file");
}

TEST_F(DamagedEuroc, ImuStartingLateIsRefused) {
  keepImuSamples([](int k) { return k >= 168; });  // from 0.84 s on
  EXPECT_EQ(readError(),
            imu_csv_.string() +
                ": line 2: the IMU data start 0.840 s after the first camera frame; "
                "the bound is 0.050 s (10 periods of rate_hz 200 in imu0/sensor.yaml)");
}

TEST_F(DamagedEuroc, ImuEndingEarlyIsRefused) {
  keepImuSamples([](int k) { return k <= 232; });  // until 1.16 s of the frames' 2 s
  EXPECT_EQ(readError(),
            imu_csv_.string() +
                ": line 234: the IMU data end 0.840 s before the last camera frame; "
                "the bound is 0.050 s (10 periods of rate_hz 200 in imu0/sensor.yaml)");
}

TEST_F(DamagedEuroc, ImuGapAboveTheBoundIsRefusedAndOneAtTheBoundIsNot) {
  keepImuSamples([](int k) { return k <= 100 || k >= 400; });  // 0.5 s .. 2.0 s missing
  EXPECT_EQ(readError(), imu_csv_.string() +
                             ": gap of 1.500 s between lines 102 and 103; the bound is 0.050 s "
                             "(10 periods of rate_hz 200 in imu0/sensor.yaml)");
  SetUp();
  keepImuSamples([](int k) { return k <= 100 || k >= 110; });  // 9 samples lost: 50 ms
  EXPECT_EQ(readError(), "no error");
  SetUp();
  keepImuSamples([](int k) { return k <= 100 || k >= 111; });  // 10 samples lost: 55 ms
  EXPECT_EQ(readError(), imu_csv_.string() +
                             ": gap of 0.055 s between lines 102 and 103; the bound is 0.050 s "
                             "(10 periods of rate_hz 200 in imu0/sensor.yaml)");
}

TEST_F(DamagedEuroc, CameraListsAndImagesAreChecked) {
  const fs::path cam0_csv = dir_ / "mav0" / "cam0" / "data.csv";
  const std::string list = readFile(cam0_csv);
  writeFileAtomic(cam0_csv, "#timestamp [ns],filename\n");
  EXPECT_EQ(readError(), cam0_csv.string() + ": no images listed");
  writeFileAtomic(cam0_csv, list);
  // a listed image that is not there
  const fs::path image =
      dir_ / "mav0" / "cam1" / "data" / (std::to_string(kT0 + 250'000'000) + ".png");
  fs::remove(image);
  EXPECT_EQ(readError(), image.string() + ": no such image file (listed on line 7 of " +
                             (dir_ / "mav0" / "cam1" / "data.csv").string() + ")");
  SetUp();
  // cameras of two sizes cannot be a rectified stereo pair
  const fs::path cam1_yaml = dir_ / "mav0" / "cam1" / "sensor.yaml";
  std::string yaml = readFile(cam1_yaml);
  yaml.replace(yaml.find("resolution: [8, 4]"), 18, "resolution: [8, 6]");
  writeFileAtomic(cam1_yaml, yaml);
  EXPECT_EQ(readError(), cam1_yaml.string() + ": resolution 8x6 differs from cam0's 8x4");
}

TEST_F(DamagedEuroc, ImageOfTheWrongSizeThrowsNamingTheFile) {
  const EurocSequence s = readEuroc(dir_);
  const fs::path image = dir_ / "mav0" / "cam0" / "data" / s.cam0_images[3].filename;
  writeFileAtomic(image, render::encodePng(sensors::Image8{
                             .width = 6, .height = 4, .pixels = std::vector<std::uint8_t>(24, 7)}));
  EXPECT_EQ(readEurocImage(s, 1, 3).width, 8);  // the other camera's is fine
  try {
    readEurocImage(s, 0, 3);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()),
              image.string() + ": the image is 6x4 px, but the resolution in " +
                  (dir_ / "mav0" / "cam0" / "sensor.yaml").string() + " is 8x4");
  }
}

}  // namespace
}  // namespace clb::io
