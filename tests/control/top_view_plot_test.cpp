#include "clbench/control/top_view_plot.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "clbench/core/error.hpp"

namespace clb::control {
namespace {

std::uint32_t bigEndian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(bytes[at + i]);
  return v;
}

TEST(TopViewPlot, EncodesAPngOfTheRequestedWidth) {
  TopViewPlot plot{.title = "test", .width_px = 400};
  plot.series.push_back({.label = "line", .points = {Vec2(0, 0), Vec2(4, 2)}, .rgb = {0, 0, 255}});
  plot.series.push_back({.label = "marks",
                         .points = {Vec2(1, 1)},
                         .headings = {0.5},
                         .style = PlotSeries::Style::kMarkers});
  const std::string png = renderTopViewPng(plot);
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(bigEndian(png, 16), 400u);
  EXPECT_GT(bigEndian(png, 20), 100u);     // height follows the data's aspect ratio
  EXPECT_EQ(renderTopViewPng(plot), png);  // deterministic
}

TEST(TopViewPlot, RejectsAnEmptyPlot) {
  EXPECT_THROW(renderTopViewPng(TopViewPlot{}), InvalidArgument);
}

}  // namespace
}  // namespace clb::control
