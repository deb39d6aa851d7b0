#pragma once
// Drawing pieces shared by the library's PNG plots (control/top_view_plot,
// metrics/error_plot). Private to the library: not installed, not part of the API.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace clb::plot {

inline constexpr int kFont = 0;  // cv::FONT_HERSHEY_SIMPLEX
inline const cv::Scalar kTextColor(60, 60, 60);
inline const cv::Scalar kMajorGridColor(200, 200, 200);
inline const cv::Scalar kMinorGridColor(235, 235, 235);
inline const cv::Scalar kFrameColor(120, 120, 120);

/// OpenCV's BGR colour of an RGB triple.
cv::Scalar bgr(const std::array<std::uint8_t, 3>& rgb);

/// An axis range widened to whole ticks: lo, hi and the tick step.
struct TickAxis {
  double lo, hi, step;
};
/// [lo, hi] widened to whole round steps (1, 2 or 5 times a power of ten) giving about
/// `target` intervals; an empty range gets a unit width around it.
TickAxis niceAxis(double lo, double hi, int target);

/// A tick or axis value, shortest form ("%g").
std::string formatNumber(double value);

/// A major grid line across the plot at row `y`, from x = `left` to x = `right`, with its
/// tick label right-aligned 8 px left of `left`.
void drawYGridLine(cv::Mat& image, int y, int left, int right, const std::string& label);

/// The plot title at the top left, at x = `left`.
void drawTitle(cv::Mat& image, const std::string& title, int left);

/// One legend row: a line (or a circle marker) in the series' colour, then its label.
struct LegendEntry {
  std::string label;
  std::array<std::uint8_t, 3> rgb{0, 0, 0};
  bool marker = false;
  int thickness_px = 2;
};
/// A framed legend box with its top-left corner at `corner` (or its top-right corner when
/// `anchor_right`); its width fits the longest label.
void drawLegend(cv::Mat& image, cv::Point corner, const std::vector<LegendEntry>& entries,
                bool anchor_right = false);

/// The image's PNG bytes; throws FileError when OpenCV cannot encode it.
std::vector<unsigned char> encodePng(const cv::Mat& image);

}  // namespace clb::plot
