#include "clbench/metrics/error_plot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"
#include "plot/plot_drawing.hpp"

namespace clb::metrics {
std::vector<unsigned char> renderErrorPlotPng(const std::vector<ErrorSeries>& series,
                                              const std::string& title,
                                              const ErrorPlotOptions& options) {
  if (options.width_px < 300 || options.height_px < 200)
    throw InvalidArgument("error plot: the image must be at least 300 x 200 px");
  double t_min = 1e300, t_max = -1e300, v_min = 0.0, v_max = -1e300;
  for (const ErrorSeries& s : series) {
    if (s.t_s.size() != s.value.size())
      throw InvalidArgument("error plot: series '" + s.label + "' has " +
                            std::to_string(s.t_s.size()) + " times but " +
                            std::to_string(s.value.size()) + " values");
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      if (!std::isfinite(s.t_s[i]) || !std::isfinite(s.value[i])) continue;
      t_min = std::min(t_min, s.t_s[i]);
      t_max = std::max(t_max, s.t_s[i]);
      v_min = std::min(v_min, s.value[i]);
      v_max = std::max(v_max, s.value[i]);
    }
  }
  if (t_min > t_max) throw InvalidArgument("error plot: nothing to plot");
  const plot::TickAxis x = plot::niceAxis(t_min, t_max, 10);
  const plot::TickAxis y =
      plot::niceAxis(v_min, v_max > v_min ? v_max * 1.05 - 0.05 * v_min : v_max, 6);

  const int left = 80, right = 20, top = 60, bottom = 55;
  const int w = options.width_px, h = options.height_px;
  const double sx = (w - left - right) / (x.hi - x.lo);
  const double sy = (h - top - bottom) / (y.hi - y.lo);
  const auto toPixel = [&](double t, double v) {
    return cv::Point(static_cast<int>(std::lround(left + (t - x.lo) * sx)),
                     static_cast<int>(std::lround(h - bottom - (v - y.lo) * sy)));
  };
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));

  // grid and numbered ticks at every step
  for (double t = x.lo; t <= x.hi + 1e-9 * x.step; t += x.step) {
    const double tick = std::abs(t) < 1e-9 * x.step ? 0.0 : t;
    cv::line(image, toPixel(tick, y.lo), toPixel(tick, y.hi), plot::kMajorGridColor, 1);
    const std::string text = plot::formatNumber(tick);
    int baseline = 0;
    const int tw = cv::getTextSize(text, plot::kFont, 0.45, 1, &baseline).width;
    cv::putText(image, text, toPixel(tick, y.lo) + cv::Point(-tw / 2, 20), plot::kFont, 0.45,
                plot::kTextColor, 1, cv::LINE_AA);
  }
  for (double v = y.lo; v <= y.hi + 1e-9 * y.step; v += y.step) {
    const double tick = std::abs(v) < 1e-9 * y.step ? 0.0 : v;
    cv::line(image, toPixel(x.lo, tick), toPixel(x.hi, tick), plot::kMajorGridColor, 1);
    const std::string text = plot::formatNumber(tick);
    int baseline = 0;
    const int tw = cv::getTextSize(text, plot::kFont, 0.45, 1, &baseline).width;
    cv::putText(image, text, toPixel(x.lo, tick) + cv::Point(-tw - 8, 5), plot::kFont, 0.45,
                plot::kTextColor, 1, cv::LINE_AA);
  }
  cv::rectangle(image, toPixel(x.lo, y.hi), toPixel(x.hi, y.lo), plot::kFrameColor, 1);
  int baseline = 0;
  const int xw = cv::getTextSize(options.x_label, plot::kFont, 0.5, 1, &baseline).width;
  cv::putText(image, options.x_label, cv::Point(left + (w - left - right - xw) / 2, h - 10),
              plot::kFont, 0.5, plot::kTextColor, 1, cv::LINE_AA);
  cv::putText(image, options.y_label, cv::Point(10, top - 16), plot::kFont, 0.5, plot::kTextColor,
              1, cv::LINE_AA);
  // the title centred, clear of the y label at the top left
  const int title_w = cv::getTextSize(title, plot::kFont, 0.7, 1, &baseline).width;
  plot::drawTitle(image, title, std::max(left + 60, (w - title_w) / 2));

  // curves, broken at non-finite values
  for (const ErrorSeries& s : series) {
    std::vector<cv::Point> run;
    const auto flush = [&] {
      if (run.size() == 1) cv::circle(image, run[0], 2, plot::bgr(s.rgb), cv::FILLED, cv::LINE_AA);
      if (run.size() > 1) cv::polylines(image, run, false, plot::bgr(s.rgb), 2, cv::LINE_AA);
      run.clear();
    };
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      if (std::isfinite(s.t_s[i]) && std::isfinite(s.value[i])) {
        run.push_back(toPixel(s.t_s[i], s.value[i]));
      } else {
        flush();
      }
    }
    flush();
  }

  std::vector<plot::LegendEntry> legend;
  for (const ErrorSeries& s : series) legend.push_back({s.label, s.rgb});
  plot::drawLegend(image, cv::Point(w - right - 10, top + 10), legend, true);
  return plot::encodePng(image);
}

}  // namespace clb::metrics
