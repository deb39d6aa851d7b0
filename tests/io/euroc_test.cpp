#include "clbench/io/euroc.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/features2d.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"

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
  const render::Image8 img = readEurocImage(s, 1, 39);
  EXPECT_EQ(img.width, 752);
  EXPECT_EQ(img.height, 480);
}

/// Row offsets (right minus left) of ORB matches between two images.
std::vector<double> matchedRowOffsets(const render::Image8& left, const render::Image8& right) {
  auto mat = [](const render::Image8& i) {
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
  const render::CameraParams& cam = rectifier.rectifiedCamera();
  EXPECT_NEAR(cam.baseline, 0.110, 0.002);
  EXPECT_EQ(cam.distortion_coeffs, Eigen::Vector4d::Zero());
  std::vector<double> raw_dy, rect_dy;
  for (std::size_t i : {0u, 20u, 39u}) {
    const render::Image8 l = readEurocImage(s, 0, i), r = readEurocImage(s, 1, i);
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
  std::vector<render::StereoImages> frames;
  Trajectory truth;
  for (int i = 0; i < 3; ++i) {
    render::StereoImages img;
    for (render::Image8* im : {&img.left, &img.right}) {
      *im = render::Image8{.width = 8, .height = 4, .pixels = std::vector<std::uint8_t>(32)};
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

}  // namespace
}  // namespace clb::io
