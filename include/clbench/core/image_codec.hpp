#pragma once
/// \file PNG encoding (our own writer on zlib) and image decoding (Debian's stb_image),
/// so that libclbench does not load OpenCV's imgcodecs and its large dependency tree at
/// every start of the program.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace clb {

/// A view of pixels to encode: `channels` interleaved samples per pixel (1 = gray, 3 =
/// colour), `bit_depth` 8 (uint8) or 16 (uint16 in host order), rows top to bottom,
/// `stride_bytes` apart (0: packed).
struct PixelView {
  const void* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 1;
  int bit_depth = 8;
  std::size_t stride_bytes = 0;
  bool bgr = false;  ///< colour samples in blue, green, red order (OpenCV's), written as RGB
};

/// The PNG file of `image`; deterministic (same pixels, same bytes). Throws InvalidArgument
/// for an unsupported view.
std::string encodePng(const PixelView& image);

/// An 8-bit gray image read from a file.
struct Gray8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, width * height
};

/// Reads a PNG, JPEG, BMP, TGA or PNM file as 8-bit gray (colour is converted to its
/// luminance). Throws FileError naming the file when it cannot be read or decoded.
Gray8 readGray8(const std::filesystem::path& file);

}  // namespace clb
