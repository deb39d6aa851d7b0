#include "clbench/world/texture.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clbench/core/random.hpp"

namespace clb::world {
namespace {

std::uint64_t hashOf(const std::vector<std::uint8_t>& v) {
  return stableHash(std::string_view(reinterpret_cast<const char*>(v.data()), v.size()));
}

TEST(Texture, MipChainHalvesDownToOneTexel) {
  std::vector<std::uint8_t> texels(10 * 6);
  for (std::size_t i = 0; i < texels.size(); ++i)
    texels[i] = static_cast<std::uint8_t>(i % 2 ? 200 : 100);
  const Texture t = Texture::fromLevel0(10, 6, texels, false);
  ASSERT_EQ(t.levels.size(), 4u);  // 10x6, 5x3, 2x1, 1x1
  EXPECT_EQ(t.levels[1].width, 5);
  EXPECT_EQ(t.levels[1].height, 3);
  EXPECT_EQ(t.levels[3].width, 1);
  EXPECT_EQ(t.levels[1].texels[0], 150);  // box filter of alternating 100/200
}

TEST(Texture, GeneratorsAreDeterministicAndInstancesDiffer) {
  for (SurfaceKind kind :
       {SurfaceKind::kBricks, SurfaceKind::kDoor, SurfaceKind::kPillar, SurfaceKind::kOffice,
        SurfaceKind::kLab, SurfaceKind::kHall, SurfaceKind::kElevator, SurfaceKind::kTable}) {
    Canvas a(256, 320, 128.0, 0.5f), b(256, 320, 128.0, 0.5f), c(256, 320, 128.0, 0.5f);
    drawSurface(kind, 7, a);
    drawSurface(kind, 7, b);
    drawSurface(kind, 8, c);
    EXPECT_EQ(hashOf(quantize(a)), hashOf(quantize(b))) << static_cast<int>(kind);
    EXPECT_NE(hashOf(quantize(a)), hashOf(quantize(c))) << static_cast<int>(kind);
    // structure: not a flat fill
    const auto q = quantize(a);
    double mean = 0, var = 0;
    for (auto v : q) mean += v;
    mean /= static_cast<double>(q.size());
    for (auto v : q) var += (v - mean) * (v - mean);
    EXPECT_GT(std::sqrt(var / static_cast<double>(q.size())), 3.0) << static_cast<int>(kind);
  }
}

TEST(Texture, FloorTilesVary) {
  Canvas a(256, 256, 64.0, 0.5f);
  drawFloor(3, 0.6, a);
  const auto q = quantize(a);
  // centres of two neighbouring tiles differ (each tile its own shade) or grout shows
  int distinct = 0;
  for (int i = 0; i < 5; ++i) {
    const int x = static_cast<int>((0.3 + 0.6 * i) * 64), y = static_cast<int>(0.3 * 64);
    const int x2 = static_cast<int>((0.9 + 0.6 * i) * 64);
    distinct += std::abs(q[static_cast<std::size_t>(y * 256 + x)] -
                         q[static_cast<std::size_t>(y * 256 + x2)]) > 0;
  }
  EXPECT_GE(distinct, 3);
}

}  // namespace
}  // namespace clb::world
