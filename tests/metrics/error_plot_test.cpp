#include "clbench/metrics/error_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "clbench/core/error.hpp"

namespace clb::metrics {
namespace {

ErrorSeries ramp(const std::string& label, double slope, std::array<std::uint8_t, 3> rgb) {
  ErrorSeries s{.label = label, .rgb = rgb};
  for (int i = 0; i <= 100; ++i) {
    s.t_s.push_back(0.2 * i);
    s.value.push_back(slope * 0.2 * i + 0.01 * std::sin(i));
  }
  return s;
}

TEST(ErrorPlot, DecodesToTheRequestedSize) {
  const std::vector<ErrorSeries> series{ramp("tracking", 0.01, {200, 0, 0}),
                                        ramp("estimation", 0.004, {0, 0, 200})};
  const std::vector<unsigned char> png =
      renderErrorPlotPng(series, "errors", {.width_px = 640, .height_px = 360});
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 360);
  // the curves are drawn: some pixels carry the first series' colour (BGR 0, 0, 200)
  int red = 0;
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c)
      if (image.at<cv::Vec3b>(r, c) == cv::Vec3b(0, 0, 200)) ++red;
  EXPECT_GT(red, 100);
  EXPECT_EQ(renderErrorPlotPng(series, "errors", {.width_px = 640, .height_px = 360}), png);
}

TEST(ErrorPlot, DifferentInputsGiveDifferentImages) {
  const std::vector<ErrorSeries> a{ramp("run", 0.01, {200, 0, 0})};
  const std::vector<ErrorSeries> b{ramp("run", 0.02, {200, 0, 0})};
  EXPECT_NE(renderErrorPlotPng(a, "t"), renderErrorPlotPng(b, "t"));
  EXPECT_NE(renderErrorPlotPng(a, "t"), renderErrorPlotPng(a, "another title"));
}

TEST(ErrorPlot, HandlesGapsAndFlatSeries) {
  ErrorSeries gaps = ramp("gaps", 0.01, {0, 120, 0});
  gaps.value[50] = std::numeric_limits<double>::quiet_NaN();
  const ErrorSeries flat{.label = "zero", .t_s = {1.0, 2.0}, .value = {0.0, 0.0}};
  const ErrorSeries single{.label = "one", .t_s = {3.0}, .value = {0.5}};
  for (const auto& s : {gaps, flat, single})
    EXPECT_FALSE(cv::imdecode(renderErrorPlotPng({s}, "x"), cv::IMREAD_COLOR).empty()) << s.label;
}

TEST(ErrorPlot, RejectsBadInput) {
  EXPECT_THROW(renderErrorPlotPng({}, "empty"), InvalidArgument);
  const ErrorSeries mismatched{.label = "m", .t_s = {1.0, 2.0}, .value = {0.0}};
  EXPECT_THROW(renderErrorPlotPng({mismatched}, "m"), InvalidArgument);
  const ErrorSeries all_nan{.label = "n", .t_s = {1.0}, .value = {std::nan("")}};
  EXPECT_THROW(renderErrorPlotPng({all_nan}, "n"), InvalidArgument);
  EXPECT_THROW(renderErrorPlotPng({ramp("r", 1, {})}, "small", {.width_px = 100}), InvalidArgument);
}

}  // namespace
}  // namespace clb::metrics
