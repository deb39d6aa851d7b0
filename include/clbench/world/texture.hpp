#pragma once
/// \file Grayscale textures with a mip chain, and the procedural surface generators.
#include <cstdint>
#include <string>
#include <vector>

#include "clbench/world/world_spec.hpp"

namespace clb::world {

/// A grayscale (8-bit albedo) texture and its mip chain. Texture coordinates (s, t) are
/// normalized: s = 0..1 across the width of level 0, t = 0..1 down its rows.
struct Texture {
  struct Level {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> texels;  ///< row-major, width * height
  };
  std::vector<Level> levels;  ///< levels[0] full resolution, each next one half (box filter)
  bool repeat = false;        ///< true: coordinates wrap (repeat); false: clamp to the edge

  /// Builds a texture from level 0 and computes its mip chain down to 1 x 1.
  /// Precondition: width, height > 0 and texels.size() == width * height.
  static Texture fromLevel0(int width, int height, std::vector<std::uint8_t> texels, bool repeat);
};

/// A float canvas on which the generators draw; albedo values in [0, 1]. Row 0 is the
/// bottom of a wall face (v up in the world), column 0 its left end seen from the front.
struct Canvas {
  int width = 0;
  int height = 0;
  double texels_per_m = 1.0;
  std::vector<float> value;  ///< row-major

  Canvas(int w, int h, double density, float fill);
  float& at(int x, int y) {
    return value[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(x)];
  }
};

/// Draws one face of a wall of family `kind` over the whole canvas (the canvas covers the
/// face: width = length, height = wall height). `seed` makes the instance (use
/// stableHash of the wall name and face). Deterministic: same inputs, same texels.
void drawSurface(SurfaceKind kind, std::uint64_t seed, Canvas& canvas);

/// Draws the floor: tiles of `tile_size_m` with their own shade, grout, speckle and scuffs.
void drawFloor(std::uint64_t seed, double tile_size_m, Canvas& canvas);

/// Softens a canvas with a 3 x 3 binomial filter (edges of drawn shapes become about
/// two texels wide, as in a photograph, instead of one-texel steps).
void soften(Canvas& canvas);

/// Quantizes a canvas to 8 bits: v' = m + contrast * (v - m) with m the canvas mean (the
/// surface keeps its overall brightness), clamped to [0, 1].
std::vector<std::uint8_t> quantize(const Canvas& canvas, double contrast = 1.0);

}  // namespace clb::world
