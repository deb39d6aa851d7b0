#pragma once
/// \file A plot of planar paths seen from above (world x right, y up) as a PNG image.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "clbench/core/geometry.hpp"

namespace clb::control {

/// One thing to draw, in world coordinates (m).
struct PlotSeries {
  enum class Style { kLine, kMarkers };
  std::string label;             ///< legend entry; empty: not in the legend
  std::vector<Vec2> points;      ///< m, world frame
  std::vector<double> headings;  ///< rad, optional (kMarkers): an arrow per point
  std::array<std::uint8_t, 3> rgb{0, 0, 0};
  Style style = Style::kLine;
  int thickness_px = 2;
};

struct TopViewPlot {
  std::string title;
  std::vector<PlotSeries> series;
  int width_px = 1200;  ///< image width; the height follows the data's aspect ratio
};

/// Draws the series with a 1 m grid, axis labels in metres, a scale bar and a legend, and
/// returns the PNG file's bytes. Throws InvalidArgument when there is nothing to draw.
std::string renderTopViewPng(const TopViewPlot& plot);

}  // namespace clb::control
