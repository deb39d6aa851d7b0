#include "clbench/core/image_codec.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"
#include "clbench/core/random.hpp"

namespace clb {
namespace {
namespace fs = std::filesystem;

cv::Mat decode(const std::string& png) {
  return cv::imdecode(std::vector<std::uint8_t>(png.begin(), png.end()), cv::IMREAD_UNCHANGED);
}

template <typename T>
cv::Mat randomImage(int rows, int cols, int type, std::uint64_t seed) {
  cv::Mat m(rows, cols, type);
  Rng rng = RandomStreams(seed).stream("image");
  auto* p = reinterpret_cast<T*>(m.data);
  for (std::size_t i = 0; i < m.total() * static_cast<std::size_t>(m.channels()); ++i) {
    // smooth gradients plus noise exercise every filter type
    p[i] = static_cast<T>(static_cast<double>(i % 97) * 2.0 + rng.uniform() * 40.0);
  }
  return m;
}

TEST(ImageCodec, GrayPngDecodesToTheSamePixels) {
  const cv::Mat m = randomImage<std::uint8_t>(37, 53, CV_8UC1, 1);
  const std::string png = encodePng(PixelView{.data = m.data, .width = m.cols, .height = m.rows});
  const cv::Mat back = decode(png);
  ASSERT_EQ(back.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
  EXPECT_EQ(png, encodePng(PixelView{.data = m.data, .width = m.cols, .height = m.rows}))
      << "deterministic";
}

TEST(ImageCodec, SixteenBitPngKeepsEveryValue) {
  const cv::Mat m = randomImage<std::uint16_t>(20, 31, CV_16UC1, 2) * 300;
  const cv::Mat back = decode(
      encodePng(PixelView{.data = m.data, .width = m.cols, .height = m.rows, .bit_depth = 16}));
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
}

TEST(ImageCodec, BgrViewWithStrideIsWrittenAsRgb) {
  const cv::Mat big = randomImage<std::uint8_t>(30, 40, CV_8UC3, 3);
  const cv::Mat roi = big(cv::Rect(5, 3, 21, 17));  // stride larger than the row
  const std::string png = encodePng(PixelView{.data = roi.data,
                                              .width = roi.cols,
                                              .height = roi.rows,
                                              .channels = 3,
                                              .stride_bytes = roi.step,
                                              .bgr = true});
  const cv::Mat back = decode(png);  // OpenCV decodes into BGR
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(back, roi, cv::NORM_INF), 0.0);
}

TEST(ImageCodec, RejectsUnsupportedViews) {
  const std::uint8_t pixel = 0;
  EXPECT_THROW(encodePng(PixelView{.data = &pixel, .width = 1, .height = 1, .channels = 2}),
               InvalidArgument);
  EXPECT_THROW(encodePng(PixelView{.data = &pixel, .width = 1, .height = 1, .bit_depth = 4}),
               InvalidArgument);
  EXPECT_THROW(encodePng(PixelView{.data = nullptr, .width = 1, .height = 1}), InvalidArgument);
}

TEST(ImageCodec, ReadsGrayFromPngAndColourAsLuminance) {
  const fs::path dir = fs::temp_directory_path() / ("clbench_codec_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const cv::Mat gray = randomImage<std::uint8_t>(12, 9, CV_8UC1, 4);
  writeFileAtomic(dir / "gray.png",
                  encodePng(PixelView{.data = gray.data, .width = gray.cols, .height = gray.rows}));
  const Gray8 g = readGray8(dir / "gray.png");
  ASSERT_EQ(g.width, 9);
  ASSERT_EQ(g.height, 12);
  EXPECT_EQ(cv::norm(cv::Mat(12, 9, CV_8UC1, const_cast<std::uint8_t*>(g.pixels.data())), gray,
                     cv::NORM_INF),
            0.0);

  cv::Mat colour(4, 4, CV_8UC3, cv::Scalar(0, 0, 255));  // pure red
  cv::imwrite((dir / "red.jpg").string(), colour);
  const Gray8 red = readGray8(dir / "red.jpg");
  EXPECT_NEAR(red.pixels[5], 0.299 * 255, 6.0);
  fs::remove_all(dir);
}

TEST(ImageCodec, UnreadableFilesNameTheFile) {
  const fs::path file =
      fs::temp_directory_path() / ("clbench_codec_bad_" + std::to_string(::getpid()) + ".png");
  writeFileAtomic(file, "not a png");
  try {
    readGray8(file);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  fs::remove(file);
  EXPECT_THROW(readGray8(file), FileError);
}

}  // namespace
}  // namespace clb
