#include "clbench/control/top_view_plot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"
#include "plot/plot_drawing.hpp"

namespace clb::control {
namespace {

using plot::bgr;
using plot::formatNumber;

// world (m) to pixel mapping: x right, y up
struct Frame {
  double x_min, y_max, scale;  // scale: px per metre
  int left, top;               // pixel offset of (x_min, y_max)
  cv::Point toPixel(const Vec2& p) const {
    return cv::Point(static_cast<int>(std::lround(left + (p.x() - x_min) * scale)),
                     static_cast<int>(std::lround(top + (y_max - p.y()) * scale)));
  }
};

}  // namespace

std::string renderTopViewPng(const TopViewPlot& plot) {
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  for (const PlotSeries& s : plot.series) {
    for (const Vec2& p : s.points) {
      x_min = std::min(x_min, p.x());
      x_max = std::max(x_max, p.x());
      y_min = std::min(y_min, p.y());
      y_max = std::max(y_max, p.y());
    }
  }
  if (x_min > x_max) throw InvalidArgument("nothing to plot");
  if (plot.width_px < 200) throw InvalidArgument("plot width must be at least 200 px");
  // whole metres around the data, at least 1 m of margin
  x_min = std::floor(x_min) - 1.0;
  y_min = std::floor(y_min) - 1.0;
  x_max = std::ceil(x_max) + 1.0;
  y_max = std::ceil(y_max) + 1.0;

  const int left = 60, right = 20, top = 70, bottom = 60;
  const double scale = (plot.width_px - left - right) / (x_max - x_min);
  const int height_px = top + bottom + static_cast<int>(std::lround((y_max - y_min) * scale));
  const Frame frame{x_min, y_max, scale, left, top};
  cv::Mat image(height_px, plot.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const int font = plot::kFont;

  // grid every metre, labels on the left and bottom every `label_step` metres
  const double label_step = std::max(1.0, std::ceil(40.0 / scale));
  for (double x = x_min; x <= x_max + 1e-9; x += 1.0) {
    const bool labelled = std::fmod(std::abs(x), label_step) < 1e-9;
    cv::line(image, frame.toPixel({x, y_min}), frame.toPixel({x, y_max}),
             labelled ? plot::kMajorGridColor : plot::kMinorGridColor, 1);
    if (labelled) {
      cv::putText(image, formatNumber(x), frame.toPixel({x, y_min}) + cv::Point(-8, 20), font, 0.45,
                  plot::kTextColor, 1, cv::LINE_AA);
    }
  }
  for (double y = y_min; y <= y_max + 1e-9; y += 1.0) {
    const bool labelled = std::fmod(std::abs(y), label_step) < 1e-9;
    cv::line(image, frame.toPixel({x_min, y}), frame.toPixel({x_max, y}),
             labelled ? plot::kMajorGridColor : plot::kMinorGridColor, 1);
    if (labelled) {
      cv::putText(image, formatNumber(y), frame.toPixel({x_min, y}) + cv::Point(-45, 5), font, 0.45,
                  plot::kTextColor, 1, cv::LINE_AA);
    }
  }
  cv::rectangle(image, frame.toPixel({x_min, y_max}), frame.toPixel({x_max, y_min}),
                plot::kFrameColor, 1);
  cv::putText(image, "x [m]", cv::Point(plot.width_px / 2 - 20, height_px - 12), font, 0.5,
              plot::kTextColor, 1, cv::LINE_AA);
  cv::putText(image, "y [m]", cv::Point(left + 5, top - 8), font, 0.5, plot::kTextColor, 1,
              cv::LINE_AA);
  plot::drawTitle(image, plot.title, left);

  for (const PlotSeries& s : plot.series) {
    const cv::Scalar color = bgr(s.rgb);
    if (s.style == PlotSeries::Style::kLine) {
      std::vector<cv::Point> pixels;
      pixels.reserve(s.points.size());
      for (const Vec2& p : s.points) pixels.push_back(frame.toPixel(p));
      cv::polylines(image, pixels, false, color, s.thickness_px, cv::LINE_AA);
    } else {
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        const cv::Point c = frame.toPixel(s.points[i]);
        cv::circle(image, c, 3 + s.thickness_px, color, s.thickness_px, cv::LINE_AA);
        if (i < s.headings.size()) {
          const Vec2 tip =
              s.points[i] + (30.0 / scale) * Vec2(std::cos(s.headings[i]), std::sin(s.headings[i]));
          cv::arrowedLine(image, c, frame.toPixel(tip), color, 1, cv::LINE_AA, 0, 0.3);
        }
      }
    }
  }

  // scale bar: the largest of 1, 2, 5, 10 m that fits in a fifth of the width
  double bar_m = 1.0;
  for (double candidate : {2.0, 5.0, 10.0, 20.0, 50.0}) {
    if (candidate * scale <= (plot.width_px - left - right) / 5.0) bar_m = candidate;
  }
  const cv::Point bar_right(plot.width_px - right - 10, height_px - bottom - 15);
  const cv::Point bar_left = bar_right - cv::Point(static_cast<int>(std::lround(bar_m * scale)), 0);
  cv::rectangle(image, bar_left - cv::Point(5, 22), bar_right + cv::Point(5, 6),
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::line(image, bar_left, bar_right, cv::Scalar(0, 0, 0), 3);
  cv::putText(image, formatNumber(bar_m) + " m", bar_left + cv::Point(0, -8), font, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);

  // legend, top left inside the frame
  std::vector<plot::LegendEntry> legend;
  for (const PlotSeries& s : plot.series) {
    if (s.label.empty()) continue;
    legend.push_back({s.label, s.rgb, s.style == PlotSeries::Style::kMarkers, s.thickness_px});
  }
  plot::drawLegend(image, cv::Point(left + 10, top + 10), legend);

  const std::vector<unsigned char> png = plot::encodePng(image);
  return std::string(png.begin(), png.end());
}

}  // namespace clb::control
