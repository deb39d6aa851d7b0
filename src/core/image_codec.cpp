#include "clbench/core/image_codec.hpp"

#include <stb/stb_image.h>
#include <zlib.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "clbench/core/error.hpp"

namespace clb {
namespace {

void putU32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((v >> shift) & 0xFF));
}

void putChunk(std::string& out, const char type[4], const std::string& data) {
  putU32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out += body;
  putU32(out, static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(body.data()),
                                               static_cast<uInt>(body.size()))));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

constexpr std::array<std::uint8_t, 4> kFilterTypes = {0, 1, 2, 4};  // None, Sub, Up, Paeth
using FilterBuffers = std::array<std::vector<std::uint8_t>, kFilterTypes.size()>;

/// One filtered scanline: the filter type (of None, Sub, Up, Paeth) whose output has the
/// smallest sum of absolute signed bytes (the usual heuristic), then the filtered bytes.
/// `candidates` are scratch rows, reused from row to row.
void filterRow(const std::uint8_t* row, const std::uint8_t* prev, std::size_t n, std::size_t bpp,
               FilterBuffers& candidates, std::string& out) {
  std::size_t best = 0;
  long best_cost = -1;
  for (std::size_t f = 0; f < kFilterTypes.size(); ++f) {
    std::vector<std::uint8_t>& c = candidates[f];
    c.resize(n);
    long cost = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const int left = i >= bpp ? row[i - bpp] : 0;
      const int up = prev != nullptr ? prev[i] : 0;
      const int up_left = (prev != nullptr && i >= bpp) ? prev[i - bpp] : 0;
      int predicted = 0;
      switch (kFilterTypes[f]) {
        case 1:
          predicted = left;
          break;
        case 2:
          predicted = up;
          break;
        case 4:
          predicted = paeth(left, up, up_left);
          break;
        default:
          break;
      }
      c[i] = static_cast<std::uint8_t>(row[i] - predicted);
      cost += std::abs(static_cast<int>(static_cast<std::int8_t>(c[i])));
    }
    if (best_cost < 0 || cost < best_cost) {
      best_cost = cost;
      best = f;
    }
  }
  out.push_back(static_cast<char>(kFilterTypes[best]));
  out.append(reinterpret_cast<const char*>(candidates[best].data()), n);
}

}  // namespace

std::string encodePng(const PixelView& image) {
  if (image.data == nullptr || image.width <= 0 || image.height <= 0 ||
      (image.channels != 1 && image.channels != 3) ||
      (image.bit_depth != 8 && image.bit_depth != 16)) {
    throw InvalidArgument("encodePng: need a non-empty 8- or 16-bit image with 1 or 3 channels");
  }
  const std::size_t sample_bytes = static_cast<std::size_t>(image.bit_depth / 8);
  const std::size_t bpp = sample_bytes * static_cast<std::size_t>(image.channels);
  const std::size_t row_bytes = bpp * static_cast<std::size_t>(image.width);
  const std::size_t stride = image.stride_bytes != 0 ? image.stride_bytes : row_bytes;

  // PNG samples are big-endian RGB: convert each row, then filter it
  std::string scanlines;
  scanlines.reserve((row_bytes + 1) * static_cast<std::size_t>(image.height));
  std::vector<std::uint8_t> row(row_bytes), prev(row_bytes);
  FilterBuffers candidates;
  const auto* base = static_cast<const std::uint8_t*>(image.data);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* src = base + stride * static_cast<std::size_t>(y);
    for (int x = 0; x < image.width; ++x) {
      for (int ch = 0; ch < image.channels; ++ch) {
        const int src_ch = (image.bgr && image.channels == 3) ? 2 - ch : ch;
        const std::size_t s =
            (static_cast<std::size_t>(x) * image.channels + src_ch) * sample_bytes;
        const std::size_t d = (static_cast<std::size_t>(x) * image.channels + ch) * sample_bytes;
        if (sample_bytes == 1) {
          row[d] = src[s];
        } else {
          std::uint16_t v;
          std::memcpy(&v, src + s, 2);
          row[d] = static_cast<std::uint8_t>(v >> 8);
          row[d + 1] = static_cast<std::uint8_t>(v & 0xFF);
        }
      }
    }
    filterRow(row.data(), y > 0 ? prev.data() : nullptr, row_bytes, bpp, candidates, scanlines);
    std::swap(row, prev);
  }

  uLongf compressed_size = compressBound(static_cast<uLong>(scanlines.size()));
  std::string compressed(compressed_size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(compressed.data()), &compressed_size,
                           reinterpret_cast<const Bytef*>(scanlines.data()),
                           static_cast<uLong>(scanlines.size()), 6);
  CLB_CHECK(rc == Z_OK, "zlib compress2 failed: ", rc);
  compressed.resize(compressed_size);

  std::string header;
  putU32(header, static_cast<std::uint32_t>(image.width));
  putU32(header, static_cast<std::uint32_t>(image.height));
  header.push_back(static_cast<char>(image.bit_depth));
  header.push_back(static_cast<char>(image.channels == 1 ? 0 : 2));  // colour type gray / RGB
  header.append(3, '\0');  // deflate, adaptive filters, no interlace

  std::string png("\x89PNG\r\n\x1a\n", 8);
  putChunk(png, "IHDR", header);
  putChunk(png, "IDAT", compressed);
  putChunk(png, "IEND", std::string());
  return png;
}

Gray8 readGray8(const std::filesystem::path& file) {
  int width = 0, height = 0, channels_in_file = 0;
  const std::unique_ptr<stbi_uc, void (*)(void*)> data(
      stbi_load(file.c_str(), &width, &height, &channels_in_file, 1), stbi_image_free);
  if (data == nullptr) {
    const char* reason = stbi_failure_reason();
    throw FileError(file.string(), std::string("cannot read the image") +
                                       (reason != nullptr ? std::string(": ") + reason : ""));
  }
  Gray8 out{.width = width, .height = height, .pixels = {}};
  out.pixels.assign(
      data.get(), data.get() + static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  return out;
}

}  // namespace clb
