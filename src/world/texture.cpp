#include "clbench/world/texture.hpp"

#include <algorithm>
#include <cmath>

#include "clbench/core/error.hpp"
#include "clbench/core/random.hpp"

namespace clb::world {

Texture Texture::fromLevel0(int width, int height, std::vector<std::uint8_t> texels, bool repeat) {
  CLB_CHECK(width > 0 && height > 0, "texture size ", width, " x ", height);
  CLB_CHECK(texels.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
            "texel count does not match the size");
  Texture t;
  t.repeat = repeat;
  t.levels.push_back({width, height, std::move(texels)});
  while (t.levels.back().width > 1 || t.levels.back().height > 1) {
    const Level& src = t.levels.back();
    Level dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.texels.resize(static_cast<std::size_t>(dst.width) * static_cast<std::size_t>(dst.height));
    for (int y = 0; y < dst.height; ++y) {
      const int y0 = std::min(2 * y, src.height - 1);
      const int y1 = std::min(2 * y + 1, src.height - 1);
      for (int x = 0; x < dst.width; ++x) {
        const int x0 = std::min(2 * x, src.width - 1);
        const int x1 = std::min(2 * x + 1, src.width - 1);
        const auto px = [&](int xx, int yy) {
          return static_cast<int>(
              src.texels[static_cast<std::size_t>(yy) * static_cast<std::size_t>(src.width) +
                         static_cast<std::size_t>(xx)]);
        };
        dst.texels[static_cast<std::size_t>(y) * static_cast<std::size_t>(dst.width) +
                   static_cast<std::size_t>(x)] =
            static_cast<std::uint8_t>((px(x0, y0) + px(x1, y0) + px(x0, y1) + px(x1, y1) + 2) / 4);
      }
    }
    t.levels.push_back(std::move(dst));
  }
  return t;
}

Canvas::Canvas(int w, int h, double density, float fill)
    : width(w),
      height(h),
      texels_per_m(density),
      value(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {
  CLB_CHECK(w > 0 && h > 0, "canvas size ", w, " x ", h);
}

void soften(Canvas& canvas) {
  const int w = canvas.width, h = canvas.height;
  std::vector<float> tmp(canvas.value.size());
  const auto idx = [w](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float l = canvas.value[idx(std::max(x - 1, 0), y)],
                  r = canvas.value[idx(std::min(x + 1, w - 1), y)];
      tmp[idx(x, y)] = 0.25f * l + 0.5f * canvas.value[idx(x, y)] + 0.25f * r;
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float d = tmp[idx(x, std::max(y - 1, 0))], u = tmp[idx(x, std::min(y + 1, h - 1))];
      canvas.value[idx(x, y)] = 0.25f * d + 0.5f * tmp[idx(x, y)] + 0.25f * u;
    }
  }
}

std::vector<std::uint8_t> quantize(const Canvas& canvas, double contrast) {
  double sum = 0.0;
  for (float v : canvas.value) sum += v;
  const auto mean = static_cast<float>(sum / static_cast<double>(canvas.value.size()));
  std::vector<std::uint8_t> out(canvas.value.size());
  const auto c = static_cast<float>(contrast);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const float v = mean + c * (canvas.value[i] - mean);
    out[i] = static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
  }
  return out;
}

namespace {

/// Drawing in metres on a canvas, with its own random stream.
class Painter {
 public:
  Painter(Canvas& canvas, std::uint64_t seed) : c_(canvas), rng_(seed) {}

  Rng& rng() { return rng_; }
  double widthM() const { return c_.width / c_.texels_per_m; }
  double heightM() const { return c_.height / c_.texels_per_m; }
  double uni(double lo, double hi) { return rng_.uniform(lo, hi); }
  bool chance(double p) { return rng_.uniform() < p; }

  /// Sets (alpha = 1) or blends a rectangle [x0, x1) x [y0, y1) in metres.
  void rect(double x0, double y0, double x1, double y1, double value, double alpha = 1.0) {
    const int ix0 = px(x0, c_.width), ix1 = px(x1, c_.width);
    const int iy0 = px(y0, c_.height), iy1 = px(y1, c_.height);
    const auto a = static_cast<float>(alpha), val = static_cast<float>(value);
    for (int y = iy0; y < iy1; ++y) {
      for (int x = ix0; x < ix1; ++x) {
        float& t = c_.at(x, y);
        t = (1.0f - a) * t + a * val;
      }
    }
  }
  /// Adds `delta` over a rectangle (shading, shadows).
  void add(double x0, double y0, double x1, double y1, double delta) {
    const int ix0 = px(x0, c_.width), ix1 = px(x1, c_.width);
    const int iy0 = px(y0, c_.height), iy1 = px(y1, c_.height);
    for (int y = iy0; y < iy1; ++y) {
      for (int x = ix0; x < ix1; ++x) c_.at(x, y) += static_cast<float>(delta);
    }
  }
  /// A rectangle outline of line width `w`.
  void frame(double x0, double y0, double x1, double y1, double w, double value) {
    rect(x0, y0, x1, y0 + w, value);
    rect(x0, y1 - w, x1, y1, value);
    rect(x0, y0, x0 + w, y1, value);
    rect(x1 - w, y0, x1, y1, value);
  }
  void disk(double cx, double cy, double r, double value) {
    const int ix0 = px(cx - r, c_.width), ix1 = px(cx + r, c_.width);
    const int iy0 = px(cy - r, c_.height), iy1 = px(cy + r, c_.height);
    const double d = c_.texels_per_m;
    for (int y = iy0; y < iy1; ++y) {
      for (int x = ix0; x < ix1; ++x) {
        const double dx = (x + 0.5) / d - cx, dy = (y + 0.5) / d - cy;
        if (dx * dx + dy * dy <= r * r) c_.at(x, y) = static_cast<float>(value);
      }
    }
  }
  /// A straight stroke from (x0, y0) to (x1, y1) of width w.
  void stroke(double x0, double y0, double x1, double y1, double w, double value) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(len * c_.texels_per_m * 2.0));
    for (int i = 0; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      const double x = x0 + s * (x1 - x0), y = y0 + s * (y1 - y0);
      rect(x - w / 2, y - w / 2, x + w / 2, y + w / 2, value);
    }
  }
  /// Adds smooth value noise over a rectangle: a lattice of random values every
  /// (cell_x, cell_y) metres, interpolated with a smoothstep, amplitude +-amp.
  void noise(double x0, double y0, double x1, double y1, double cell_x, double cell_y, double amp) {
    const int ix0 = px(x0, c_.width), ix1 = px(x1, c_.width);
    const int iy0 = px(y0, c_.height), iy1 = px(y1, c_.height);
    if (ix1 <= ix0 || iy1 <= iy0) return;
    const double cx_px = std::max(1.0, cell_x * c_.texels_per_m),
                 cy_px = std::max(1.0, cell_y * c_.texels_per_m);
    const int nx = static_cast<int>((ix1 - ix0) / cx_px) + 2,
              ny = static_cast<int>((iy1 - iy0) / cy_px) + 2;
    std::vector<float> lattice(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
    for (float& l : lattice) l = static_cast<float>(rng_.uniform(-amp, amp));
    const auto at = [&](int i, int j) {
      return lattice[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                     static_cast<std::size_t>(i)];
    };
    for (int y = iy0; y < iy1; ++y) {
      const double fy = (y - iy0) / cy_px;
      const int j = static_cast<int>(fy);
      double ty = fy - j;
      ty = ty * ty * (3 - 2 * ty);
      for (int x = ix0; x < ix1; ++x) {
        const double fx = (x - ix0) / cx_px;
        const int i = static_cast<int>(fx);
        double tx = fx - i;
        tx = tx * tx * (3 - 2 * tx);
        const double top = at(i, j) + tx * (at(i + 1, j) - at(i, j));
        const double bottom = at(i, j + 1) + tx * (at(i + 1, j + 1) - at(i, j + 1));
        c_.at(x, y) += static_cast<float>(top + ty * (bottom - top));
      }
    }
  }
  /// Several octaves of value noise over the whole canvas (plain surfaces).
  void plainNoise(double coarse_cell, double amp) {
    noise(0, 0, widthM(), heightM(), coarse_cell, coarse_cell, amp);
    noise(0, 0, widthM(), heightM(), coarse_cell / 4, coarse_cell / 4, amp * 0.5);
    speckle(0, 0, widthM(), heightM(), amp * 0.5);
  }
  /// Independent per-texel noise +-amp over a rectangle.
  void speckle(double x0, double y0, double x1, double y1, double amp) {
    const int ix0 = px(x0, c_.width), ix1 = px(x1, c_.width);
    const int iy0 = px(y0, c_.height), iy1 = px(y1, c_.height);
    for (int y = iy0; y < iy1; ++y) {
      for (int x = ix0; x < ix1; ++x) c_.at(x, y) += static_cast<float>(rng_.uniform(-amp, amp));
    }
  }
  /// Lines of "text": short dark bars of random length, in a block.
  void textBlock(double x0, double y0, double x1, double y1, double line_h, double value) {
    for (double y = y1 - line_h; y >= y0; y -= line_h * uni(1.6, 2.2)) {
      double x = x0;
      while (x < x1) {
        const double w = std::min(x1, x + uni(0.3, 1.5) * line_h * 4);
        rect(x, y, w, y + line_h, value, 0.9);
        x = w + line_h * uni(0.8, 1.6);
      }
    }
  }
  /// A picture: a patchwork of shaded blocks and blobs (posters, paintings, screens).
  void picture(double x0, double y0, double x1, double y1) {
    const double w = x1 - x0, h = y1 - y0;
    rect(x0, y0, x1, y1, uni(0.2, 0.8));
    noise(x0, y0, x1, y1, w / 3, h / 3, 0.25);
    const int blocks = 2 + static_cast<int>(rng_.uniformIndex(5));
    for (int i = 0; i < blocks; ++i) {
      const double bx = x0 + uni(0, 0.8) * w, by = y0 + uni(0, 0.8) * h;
      const double bw = uni(0.1, 0.5) * w, bh = uni(0.1, 0.5) * h;
      if (chance(0.5)) {
        rect(bx, by, std::min(x1, bx + bw), std::min(y1, by + bh), uni(0.05, 0.95));
      } else {
        disk(bx, by, std::min(bw, bh) / 2, uni(0.05, 0.95));
      }
    }
  }

 private:
  int px(double m, int limit) const {
    return std::clamp(static_cast<int>(std::lround(m * c_.texels_per_m)), 0, limit);
  }
  Canvas& c_;
  Rng rng_;
};

// Each family draws over the canvas covering one wall face; y = 0 is the bottom of the
// wall box (0.45 m above the floor in the office), so the camera at 0.3 m sees mostly
// y < 2 m.

void drawBricks(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  const double course = 0.075, brick = 0.225, mortar = 0.012;
  const double base = p.uni(0.38, 0.46);
  p.rect(0, 0, W, H, 0.54);
  int row = 0;
  for (double y = 0; y < H; y += course, ++row) {
    double x = (row % 2 == 0) ? 0.0 : -brick / 2;
    for (; x < W; x += brick) {
      const double shade = base + p.rng().gaussian(0.0, 0.045);
      p.rect(x + mortar / 2, y + mortar / 2, x + brick - mortar / 2, y + course - mortar / 2,
             shade);
    }
  }
  // weathering over metres, and damp / soot patches
  p.noise(0, 0, W, H, 0.9, 0.9, 0.06);
  p.noise(0, 0, W, H, 0.15, 0.15, 0.03);
  p.speckle(0, 0, W, H, 0.03);
  const int patches = static_cast<int>(W / 4.0 * p.uni(0.5, 1.5));
  for (int i = 0; i < patches; ++i) {
    const double x = p.uni(0, W), y = p.uni(0, H * 0.7);
    p.add(x, y, x + p.uni(0.3, 1.2), y + p.uni(0.2, 0.8), p.uni(-0.12, 0.08));
  }
  // occasional plaques and pipes
  if (p.chance(0.6)) {
    const double x = p.uni(0, std::max(0.1, W - 0.6)), y = p.uni(0.6, 1.4);
    p.rect(x, y, x + 0.45, y + 0.3, 0.85);
    p.frame(x, y, x + 0.45, y + 0.3, 0.02, 0.2);
    p.textBlock(x + 0.05, y + 0.05, x + 0.4, y + 0.25, 0.025, 0.15);
  }
  if (W > 3 && p.chance(0.5)) {
    const double x = p.uni(0.5, W - 0.5);
    p.rect(x, 0, x + 0.06, H, 0.78);
    p.add(x + 0.045, 0, x + 0.06, H, -0.15);
  }
}

void drawDoor(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, p.uni(0.68, 0.78));
  p.plainNoise(0.6, 0.03);
  const double dw = std::min(0.9, W - 0.08);
  const double x0 = (W - dw) / 2 + p.uni(-1, 1) * (W - dw - 0.04) / 2 * 0.5;
  const double x1 = x0 + dw, top = std::min(H - 0.1, 1.65);
  p.rect(x0 - 0.06, 0, x1 + 0.06, top + 0.06, 0.28);  // frame
  const double leaf = p.uni(0.42, 0.6);
  p.rect(x0, 0, x1, top, leaf);
  p.noise(x0, 0, x1, top, 0.012, 0.35, 0.06);  // wood grain
  p.noise(x0, 0, x1, top, 0.3, 0.3, 0.04);
  p.rect(x0, 0, x1, 0.18, 0.72);  // kick plate (wall box starts above the floor)
  const bool right = p.chance(0.5);
  const double hx = right ? x1 - 0.14 : x0 + 0.04;
  p.rect(hx, 0.52, hx + 0.1, 0.55, 0.12);                // handle
  p.disk(hx + (right ? 0.08 : 0.02), 0.48, 0.018, 0.1);  // lock
  const double sx = (x0 + x1) / 2 - 0.11;
  p.rect(sx, 1.2, sx + 0.22, 1.3, 0.9);  // name plate
  p.textBlock(sx + 0.02, 1.22, sx + 0.2, 1.28, 0.015, 0.15);
  if (p.chance(0.5)) {  // vision panel
    const double vx = right ? x0 + 0.12 : x1 - 0.25;
    p.rect(vx, 0.8, vx + 0.13, 1.45, 0.15);
    p.stroke(vx + 0.02, 0.85, vx + 0.11, 1.3, 0.015, 0.55);
  }
}

void drawPillar(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, p.uni(0.55, 0.66));
  p.noise(0, 0, W, H, 0.5, 0.5, 0.07);
  p.noise(0, 0, W, H, 0.08, 0.08, 0.04);
  p.speckle(0, 0, W, H, 0.05);
  // formwork joints and tie holes
  const double panel = p.uni(0.5, 0.65);
  for (double x = p.uni(0.1, panel); x < W; x += panel) p.rect(x, 0, x + 0.01, H, 0.42);
  for (double y = p.uni(0.4, 0.9); y < H; y += p.uni(0.9, 1.3)) p.rect(0, y, W, y + 0.008, 0.45);
  for (double x = panel / 2; x < W; x += panel) {
    for (double y = 0.3; y < H; y += 0.6) p.disk(x + p.uni(-0.03, 0.03), y, 0.015, 0.45);
  }
  if (p.chance(0.7)) {  // a safety sign or a fire extinguisher cabinet
    const double x = p.uni(0.05, std::max(0.06, W - 0.35)), y = p.uni(0.5, 1.2);
    if (p.chance(0.5)) {
      p.rect(x, y, x + 0.3, y + 0.3, 0.32);
      p.frame(x, y, x + 0.3, y + 0.3, 0.02, 0.9);
      p.rect(x + 0.1, y + 0.05, x + 0.2, y + 0.24, 0.85);
    } else {
      p.rect(x, y, x + 0.25, y + 0.2, 0.92);
      p.textBlock(x + 0.03, y + 0.03, x + 0.22, y + 0.17, 0.02, 0.2);
    }
  }
}

/// Wall items placed along a face with plain stretches between them.
template <class DrawItem>
void placeItems(Painter& p, double gap_lo, double gap_hi, double w_lo, double w_hi, DrawItem draw) {
  const double W = p.widthM();
  double x = p.uni(0.1, gap_hi);
  while (x + w_lo < W) {
    const double w = std::min(p.uni(w_lo, w_hi), W - x - 0.05);
    if (w < w_lo * 0.6) break;
    draw(x, x + w);
    x += w + p.uni(gap_lo, gap_hi);
  }
}

void drawOffice(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, p.uni(0.7, 0.82));
  p.plainNoise(0.8, 0.025);
  p.rect(0, 0, W, 0.03, 0.4);  // bottom trim
  placeItems(p, 1.0, 2.5, 0.35, 1.6, [&](double x0, double x1) {
    const double kind = p.uni(0, 1);
    const double w = x1 - x0;
    if (kind < 0.3) {  // whiteboard
      const double y0 = p.uni(0.5, 0.7), y1 = std::min(H - 0.1, y0 + std::min(1.1, w * 0.7));
      p.rect(x0, y0, x1, y1, 0.93);
      p.frame(x0, y0, x1, y1, 0.025, 0.5);
      for (int s = 0; s < 3 + static_cast<int>(p.rng().uniformIndex(6)); ++s) {
        double sx = p.uni(x0 + 0.05, x1 - 0.1), sy = p.uni(y0 + 0.05, y1 - 0.05);
        for (int k = 0; k < 4; ++k) {
          const double nx = std::clamp(sx + p.uni(-0.15, 0.2), x0 + 0.04, x1 - 0.04);
          const double ny = std::clamp(sy + p.uni(-0.1, 0.1), y0 + 0.04, y1 - 0.04);
          p.stroke(sx, sy, nx, ny, 0.008, p.uni(0.1, 0.4));
          sx = nx, sy = ny;
        }
      }
    } else if (kind < 0.6) {  // poster
      const double pw = std::min(w, 0.7), y0 = p.uni(0.6, 1.0),
                   y1 = std::min(H - 0.1, y0 + pw * 1.4);
      p.rect(x0 - 0.02, y0 - 0.02, x0 + pw + 0.02, y1 + 0.02, 0.15);
      p.picture(x0, y0 + (y1 - y0) * 0.3, x0 + pw, y1);
      p.rect(x0, y0, x0 + pw, y0 + (y1 - y0) * 0.3, 0.9);
      p.textBlock(x0 + 0.03, y0 + 0.02, x0 + pw - 0.03, y0 + (y1 - y0) * 0.28, 0.02, 0.2);
    } else if (kind < 0.85) {  // notice board with pinned sheets
      const double y0 = p.uni(0.5, 0.8), y1 = std::min(H - 0.1, y0 + 0.8);
      p.rect(x0, y0, x1, y1, 0.47);
      p.speckle(x0, y0, x1, y1, 0.06);
      p.frame(x0, y0, x1, y1, 0.03, 0.3);
      for (int s = 0; s < 2 + static_cast<int>(w * 4); ++s) {
        const double sx = p.uni(x0 + 0.04, x1 - 0.25), sy = p.uni(y0 + 0.04, y1 - 0.33);
        p.rect(sx, sy, sx + 0.21, sy + 0.29, p.uni(0.8, 0.97));
        p.textBlock(sx + 0.02, sy + 0.02, sx + 0.19, sy + 0.26, 0.012, 0.3);
        p.disk(sx + 0.1, sy + 0.27, 0.008, 0.1);
      }
    } else {  // door-height cabinet or a clock and switches
      p.disk((x0 + x1) / 2, 1.6, 0.15, 0.95);
      p.frame((x0 + x1) / 2 - 0.15, 1.45, (x0 + x1) / 2 + 0.15, 1.75, 0.01, 0.3);
      p.stroke((x0 + x1) / 2, 1.6, (x0 + x1) / 2 + 0.08, 1.65, 0.012, 0.1);
      p.stroke((x0 + x1) / 2, 1.6, (x0 + x1) / 2, 1.72, 0.008, 0.1);
      p.rect(x0, 0.55, x0 + 0.08, 0.67, 0.92);
      p.frame(x0, 0.55, x0 + 0.08, 0.67, 0.008, 0.5);
    }
  });
}

void drawLab(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, p.uni(0.66, 0.78));
  p.plainNoise(0.7, 0.025);
  placeItems(p, 0.8, 2.0, 0.6, 1.6, [&](double x0, double x1) {
    if (p.chance(0.5)) {  // shelving with binders and boxes
      const double top = p.uni(1.4, 2.1);
      p.rect(x0, 0, x0 + 0.03, top, 0.3);
      p.rect(x1 - 0.03, 0, x1, top, 0.3);
      for (double y = 0.05; y + 0.3 < top; y += 0.36) {
        p.rect(x0, y, x1, y + 0.025, 0.35);
        double x = x0 + 0.03;
        while (x < x1 - 0.06) {
          const double bw = p.uni(0.03, 0.09), bh = p.uni(0.2, 0.31);
          if (p.chance(0.12)) {
            x += p.uni(0.05, 0.2);  // gap
            continue;
          }
          const double shade = p.uni(0.1, 0.9);
          const double xe = std::min(x1 - 0.03, x + bw);
          p.rect(x, y + 0.025, xe, y + 0.025 + bh, shade);
          if (bw > 0.05) p.rect(x + 0.01, y + 0.12, xe - 0.01, y + 0.17, shade > 0.5 ? 0.15 : 0.9);
          x = xe + 0.003;
        }
      }
    } else {  // instrument panel with knobs and displays
      const double y0 = p.uni(0.3, 0.6), y1 = y0 + p.uni(0.35, 0.7);
      p.rect(x0, y0, x1, y1, 0.22);
      p.frame(x0, y0, x1, y1, 0.02, 0.55);
      for (double x = x0 + 0.08; x < x1 - 0.08; x += p.uni(0.1, 0.25)) {
        if (p.chance(0.5)) {
          p.disk(x, y0 + (y1 - y0) * 0.3, 0.025, 0.8);
        } else {
          p.rect(x - 0.05, y0 + (y1 - y0) * 0.55, x + 0.05, y0 + (y1 - y0) * 0.8, 0.6);
          p.rect(x - 0.03, y0 + (y1 - y0) * 0.6, x + 0.01, y0 + (y1 - y0) * 0.72, 0.15);
        }
      }
    }
  });
}

void drawHall(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, p.uni(0.76, 0.85));
  p.plainNoise(1.0, 0.02);
  const double rail = p.uni(0.45, 0.6);
  p.rect(0, 0, W, rail, p.uni(0.45, 0.55));  // wainscot
  p.noise(0, 0, W, rail, 0.02, 0.4, 0.04);
  for (double x = p.uni(0, 0.6); x < W; x += p.uni(0.55, 0.65)) p.rect(x, 0, x + 0.012, rail, 0.35);
  p.rect(0, rail, W, rail + 0.04, 0.3);  // chair rail
  placeItems(p, 1.2, 3.0, 0.4, 1.1, [&](double x0, double x1) {
    const double y0 = p.uni(rail + 0.3, rail + 0.6),
                 y1 = std::min(H - 0.1, y0 + (x1 - x0) * p.uni(0.6, 1.3));
    if (p.chance(0.8)) {
      p.rect(x0 - 0.04, y0 - 0.04, x1 + 0.04, y1 + 0.04, p.uni(0.1, 0.35));
      p.rect(x0, y0, x1, y1, 0.9);
      p.picture(x0 + 0.05, y0 + 0.05, x1 - 0.05, y1 - 0.05);
    } else {  // a sign
      p.rect(x0, y0, x0 + 0.4, y0 + 0.15, 0.25);
      p.textBlock(x0 + 0.03, y0 + 0.04, x0 + 0.37, y0 + 0.11, 0.03, 0.9);
    }
  });
}

void drawElevator(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  // stone cladding
  p.rect(0, 0, W, H, 0.6);
  int row = 0;
  for (double y = 0; y < H; y += 0.3, ++row) {
    for (double x = (row % 2) * 0.3; x < W; x += 0.6) {
      p.rect(x + 0.004, y + 0.004, x + 0.596, y + 0.296, p.uni(0.6, 0.72));
    }
  }
  p.noise(0, 0, W, H, 0.15, 0.15, 0.04);
  p.speckle(0, 0, W, H, 0.03);
  for (double x = p.uni(0.3, 1.0); x + 1.3 < W; x += p.uni(2.2, 3.2)) {
    const double dw = 1.1, top = 1.65;
    p.rect(x - 0.08, 0, x + dw + 0.08, top + 0.1, 0.45);  // steel frame
    p.rect(x, 0, x + dw, top, 0.56);
    p.noise(x, 0, x + dw, top, 0.5, 0.01, 0.05);                  // brushed steel
    p.rect(x + dw / 2 - 0.005, 0, x + dw / 2 + 0.005, top, 0.2);  // seam
    p.rect(x + 0.3, top + 0.2, x + dw - 0.3, top + 0.38, 0.12);   // floor indicator
    p.rect(x + 0.4, top + 0.24, x + 0.48, top + 0.34, 0.85);
    p.rect(x + dw + 0.18, 0.45, x + dw + 0.3, 0.75, 0.3);  // call panel
    p.disk(x + dw + 0.24, 0.66, 0.025, 0.9);
    p.disk(x + dw + 0.24, 0.54, 0.025, 0.9);
  }
}

void drawTable(Painter& p) {
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, p.uni(0.72, 0.8));
  p.plainNoise(0.8, 0.025);
  const double desk_top = 0.3;  // about 0.75 m above the floor
  double x = p.uni(0, 0.4);
  while (x + 0.8 < W) {
    const double dw = std::min(W - x, p.uni(1.2, 1.8));
    p.rect(x, 0, x + dw, desk_top - 0.03, 0.3);           // shadow under the desk
    p.rect(x + 0.03, 0, x + 0.08, desk_top - 0.03, 0.5);  // legs
    p.rect(x + dw - 0.08, 0, x + dw - 0.03, desk_top - 0.03, 0.5);
    p.rect(x, desk_top - 0.03, x + dw, desk_top + 0.01, 0.88);  // desk top edge
    p.rect(x, desk_top - 0.035, x + dw, desk_top - 0.03, 0.2);
    const int monitors = 1 + static_cast<int>(p.rng().uniformIndex(2));
    for (int m = 0; m < monitors; ++m) {
      const double mx = x + 0.15 + m * dw / 2 + p.uni(0, 0.15), mw = p.uni(0.45, 0.6);
      if (mx + mw > x + dw) break;
      p.rect(mx + mw / 2 - 0.03, desk_top, mx + mw / 2 + 0.03, desk_top + 0.12, 0.25);
      p.rect(mx, desk_top + 0.12, mx + mw, desk_top + 0.12 + mw * 0.6, 0.1);
      p.picture(mx + 0.02, desk_top + 0.14, mx + mw - 0.02, desk_top + 0.1 + mw * 0.6);
    }
    if (p.chance(0.7)) {  // chair back in front of the desk
      const double cx = x + p.uni(0.2, dw - 0.6);
      p.rect(cx, 0, cx + 0.45, 0.45, 0.16);
      p.noise(cx, 0, cx + 0.45, 0.45, 0.05, 0.05, 0.05);
    }
    if (p.chance(0.6)) {  // a shelf above
      p.rect(x + 0.1, 1.2, x + dw - 0.1, 1.23, 0.35);
      for (double bx = x + 0.12; bx < x + dw - 0.2; bx += p.uni(0.05, 0.3)) {
        p.rect(bx, 1.23, bx + p.uni(0.03, 0.08), 1.23 + p.uni(0.15, 0.28), p.uni(0.1, 0.9));
      }
    }
    x += dw + p.uni(0.2, 0.8);
  }
}

}  // namespace

void drawSurface(SurfaceKind kind, std::uint64_t seed, Canvas& canvas) {
  Painter p(canvas, seed);
  switch (kind) {
    case SurfaceKind::kBricks:
      drawBricks(p);
      break;
    case SurfaceKind::kDoor:
      drawDoor(p);
      break;
    case SurfaceKind::kPillar:
      drawPillar(p);
      break;
    case SurfaceKind::kOffice:
      drawOffice(p);
      break;
    case SurfaceKind::kLab:
      drawLab(p);
      break;
    case SurfaceKind::kHall:
      drawHall(p);
      break;
    case SurfaceKind::kElevator:
      drawElevator(p);
      break;
    case SurfaceKind::kTable:
      drawTable(p);
      break;
  }
}

void drawFloor(std::uint64_t seed, double tile_size_m, Canvas& canvas) {
  Painter p(canvas, seed);
  const double W = p.widthM(), H = p.heightM();
  p.rect(0, 0, W, H, 0.36);  // grout
  for (double y = 0; y < H; y += tile_size_m) {
    for (double x = 0; x < W; x += tile_size_m) {
      const double shade = p.chance(0.08) ? p.uni(0.3, 0.38) : 0.5 + p.rng().gaussian(0.0, 0.03);
      p.rect(x + 0.01, y + 0.01, x + tile_size_m - 0.01, y + tile_size_m - 0.01, shade);
    }
  }
  p.noise(0, 0, W, H, 2.0, 2.0, 0.05);
  p.noise(0, 0, W, H, 0.1, 0.1, 0.03);
  p.speckle(0, 0, W, H, 0.04);
  const int scuffs = static_cast<int>(W * H / 3.0);
  for (int i = 0; i < scuffs; ++i) {
    const double x = p.uni(0, W), y = p.uni(0, H), a = p.uni(0, 2 * 3.14159265),
                 l = p.uni(0.05, 0.3);
    p.stroke(x, y, x + l * std::cos(a), y + l * std::sin(a), 0.02, p.uni(0.25, 0.4));
  }
}

}  // namespace clb::world
