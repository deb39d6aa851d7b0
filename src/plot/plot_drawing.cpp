#include "plot/plot_drawing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"
#include "clbench/core/image_codec.hpp"

namespace clb::plot {

static_assert(kFont == cv::FONT_HERSHEY_SIMPLEX);

cv::Scalar bgr(const std::array<std::uint8_t, 3>& rgb) {
  return cv::Scalar(rgb[2], rgb[1], rgb[0]);
}

namespace {
// a round tick step (1, 2 or 5 times a power of ten) giving about `target` intervals
double niceStep(double range, int target) {
  const double raw = range / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double factor = norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0;
  return factor * magnitude;
}
}  // namespace

TickAxis niceAxis(double lo, double hi, int target) {
  if (!(hi > lo) && lo == 0.0) {
    hi = 1.0;
  } else if (!(hi > lo)) {
    const double half = std::max(0.5, 0.5 * std::abs(lo));
    lo -= half;
    hi += half;
  }
  const double step = niceStep(hi - lo, target);
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step, step};
}

std::string formatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

void drawYGridLine(cv::Mat& image, int y, int left, int right, const std::string& label) {
  cv::line(image, cv::Point(left, y), cv::Point(right, y), kMajorGridColor, 1);
  int baseline = 0;
  const int tw = cv::getTextSize(label, kFont, 0.45, 1, &baseline).width;
  cv::putText(image, label, cv::Point(left - tw - 8, y + 5), kFont, 0.45, kTextColor, 1,
              cv::LINE_AA);
}

void drawTitle(cv::Mat& image, const std::string& title, int left) {
  if (title.empty()) return;
  cv::putText(image, title, cv::Point(left, 30), kFont, 0.7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void drawLegend(cv::Mat& image, cv::Point corner, const std::vector<LegendEntry>& entries,
                bool anchor_right) {
  if (entries.empty()) return;
  const int row = 22;
  int label_w = 0;
  for (const LegendEntry& e : entries) {
    int baseline = 0;
    label_w = std::max(label_w, cv::getTextSize(e.label, kFont, 0.5, 1, &baseline).width);
  }
  const int width = std::max(120, 60 + label_w);
  const int height = row * static_cast<int>(entries.size()) + 8;
  const cv::Point top_left = anchor_right ? corner - cv::Point(width, 0) : corner;
  const cv::Point bottom_right = top_left + cv::Point(width, height);
  cv::rectangle(image, top_left, bottom_right, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, top_left, bottom_right, cv::Scalar(150, 150, 150), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const cv::Point y0 = top_left + cv::Point(10, row * static_cast<int>(i) + 18);
    if (e.marker) {
      cv::circle(image, y0 + cv::Point(15, -5), 3 + e.thickness_px, bgr(e.rgb), e.thickness_px,
                 cv::LINE_AA);
    } else {
      cv::line(image, y0 + cv::Point(0, -5), y0 + cv::Point(30, -5), bgr(e.rgb), e.thickness_px,
               cv::LINE_AA);
    }
    cv::putText(image, e.label, y0 + cv::Point(40, 0), kFont, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
}

std::vector<unsigned char> encodePng(const cv::Mat& image) {
  CLB_CHECK(image.type() == CV_8UC3, "plots are 8-bit colour images");
  const std::string png = clb::encodePng(PixelView{.data = image.data,
                                                   .width = image.cols,
                                                   .height = image.rows,
                                                   .channels = 3,
                                                   .stride_bytes = image.step,
                                                   .bgr = true});
  return {png.begin(), png.end()};
}

}  // namespace clb::plot
