#pragma once
/// \file Errors over time as a PNG line plot (x: time in s, y: error, e.g. in m).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace clb::metrics {

/// One curve: value[i] at t_s[i] (seconds from the start of the run). Non-finite values
/// leave a gap in the curve.
struct ErrorSeries {
  std::string label;          ///< legend entry
  std::vector<double> t_s;    ///< s, increasing
  std::vector<double> value;  ///< same length as t_s, in the unit of the y label
  std::array<std::uint8_t, 3> rgb{0, 0, 0};
};

struct ErrorPlotOptions {
  std::string x_label = "time [s]";
  std::string y_label = "error [m]";
  int width_px = 1000;  ///< >= 300
  int height_px = 500;  ///< >= 200
};

/// Draws the series with a grid at round values, numbered axes, axis labels, the title and a
/// legend, and returns the PNG file's bytes. The y axis starts at 0 unless a value is
/// negative. Throws InvalidArgument when no series has a finite point, when t_s and value
/// differ in length, or when the image is smaller than the minimum size.
std::vector<unsigned char> renderErrorPlotPng(const std::vector<ErrorSeries>& series,
                                              const std::string& title,
                                              const ErrorPlotOptions& options = {});

}  // namespace clb::metrics
