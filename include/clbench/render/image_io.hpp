#pragma once
/// \file PNG encoding of rendered images (written atomically by the callers).
#include <string>

#include "clbench/render/renderer.hpp"

namespace clb::render {

/// 8-bit grayscale PNG bytes of `image`.
std::string encodePng(const sensors::Image8& image);

/// 16-bit grayscale PNG bytes of `depth`: millimetres, rounded, saturated at 65535;
/// 0 = no return.
std::string encodeDepthPng16(const sensors::DepthImage& depth);

/// 64-bit FNV-1a hash of the pixels (with the size), for determinism checks.
std::uint64_t imageHash(const sensors::Image8& image);

}  // namespace clb::render
