#include "clbench/render/renderer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "clbench/render/image_io.hpp"

namespace clb::render {
namespace {

/// A camera at (0, 0, h) looking along world +x.
SE3 lookingAlongX(double h) {
  return makeSE3(Mat3(sensors::defaultLeftCameraMount().linear()), Vec3(0, 0, h));
}

sensors::CameraParams smallCamera() {
  sensors::CameraParams c;
  c.width = 160;
  c.height = 96;
  c.intrinsics = Eigen::Vector4d(120, 120, 80, 48);
  return c;
}

/// One wall facing the camera: its front face is the plane x = x_face.
world::World wallAt(double x_face, std::string surface = "Office") {
  world::WorldSpec spec;
  spec.floor_size = 0;
  spec.walls = {{"front", Vec2(x_face + 0.075, 0.0), 90.0, 6.0, std::move(surface)}};
  return world::buildWorld(spec);
}

TEST(Renderer, PlaneGivesTheAnalyticDepth) {
  const world::World w = wallAt(2.925);
  const Renderer r(w, smallCamera());
  sensors::Image8 img;
  sensors::DepthImage depth;
  r.render(lookingAlongX(1.7), 1, img, &depth);
  int hits = 0;
  for (float z : depth.z) {
    if (z == 0.0f) continue;
    ++hits;
    EXPECT_NEAR(z, 2.925f, 1e-4f);
  }
  // the wall spans z 0.45..2.95 m: the whole image at this distance and height (0.53..2.87 m)
  EXPECT_EQ(hits, 160 * 96);
  EXPECT_EQ(r.stats().embree_errors, 0u);
}

TEST(Renderer, ClipRangeAndBackground) {
  const world::World w = wallAt(2.925);
  sensors::CameraParams c = smallCamera();
  c.clip_far = 2.0;  // the wall is beyond the far clip: all background
  c.noise_sigma = 0.0;
  const Renderer r(w, c);
  sensors::Image8 img;
  sensors::DepthImage depth;
  r.render(lookingAlongX(1.5), 1, img, &depth);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    EXPECT_EQ(depth.z[i], 0.0f);
    EXPECT_EQ(img.pixels[i], static_cast<std::uint8_t>(std::lround(w.lighting.background * 255)));
  }
  // the front face nearer than clip_near 0.05 is not seen: the back face 0.15 m behind is
  const world::World near = wallAt(0.04);
  const Renderer rn(near, smallCamera());
  rn.render(lookingAlongX(1.7), 1, img, &depth);
  for (float z : depth.z) EXPECT_NEAR(z, 0.19f, 1e-5f);
}

TEST(Renderer, PixelNoiseHasTheConfiguredSigma) {
  const world::World w = wallAt(2.925);
  sensors::CameraParams c = smallCamera();
  c.clip_far = 1.0;  // only background
  const Renderer r(w, c);
  sensors::Image8 img;
  r.render(lookingAlongX(1.5), 42, img, nullptr);
  double mean = 0, var = 0;
  for (auto p : img.pixels) mean += p;
  mean /= static_cast<double>(img.pixels.size());
  for (auto p : img.pixels) var += (p - mean) * (p - mean);
  const double sigma = std::sqrt(var / static_cast<double>(img.pixels.size())) / 255.0;
  EXPECT_NEAR(mean / 255.0, w.lighting.background, 0.003);
  EXPECT_NEAR(sigma, 0.02, 0.0015);  // quantization adds 1/(255 sqrt 12) in quadrature
}

TEST(Renderer, StereoDisparityIsFxBOverZ) {
  const double z = 2.925;
  const world::World w = wallAt(z, "Bricks");
  sensors::CameraParams c;  // the reference intrinsics
  c.noise_sigma = 0.0;
  const Renderer r(w, c);
  Rng rng(1);
  const sensors::StereoImages s = r.renderStereo(lookingAlongX(1.5), rng, false);
  const double expected = c.fx() * c.baseline / z;  // 13.54 px
  // block matching of patches along the rows, with a parabola through the best cost
  const auto px = [&](const sensors::Image8& im, int u, int v) {
    return static_cast<double>(im.pixels[static_cast<std::size_t>(v * im.width + u)]);
  };
  int checked = 0;
  for (int v = 100; v < 400; v += 60) {
    for (int u = 150; u < 600; u += 90) {
      std::vector<double> cost(31);
      for (int d = 0; d <= 30; ++d) {
        double sum = 0;
        for (int dv = -7; dv <= 7; ++dv) {
          for (int du = -7; du <= 7; ++du) {
            const double e = px(s.left, u + du, v + dv) - px(s.right, u + du - d, v + dv);
            sum += e * e;
          }
        }
        cost[static_cast<std::size_t>(d)] = sum;
      }
      const auto best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
      if (best == 0 || best == 30) continue;
      const double cm = cost[static_cast<std::size_t>(best - 1)],
                   c0 = cost[static_cast<std::size_t>(best)],
                   cp = cost[static_cast<std::size_t>(best + 1)];
      const double sub = best + 0.5 * (cm - cp) / (cm - 2 * c0 + cp);
      EXPECT_NEAR(sub, expected, 0.5) << "at " << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(Renderer, TheRightImageOnDemandIsRenderStereosBytesAndItsCostIsRecorded) {
  const world::World w = wallAt(2.925);
  const auto r = std::make_shared<const Renderer>(w, smallCamera());
  Rng eager_rng(11), lazy_rng(11);
  const sensors::StereoImages eager = r->renderStereo(lookingAlongX(1.5), eager_rng, false);
  const sensors::StereoCapture lazy = renderStereoOnDemand(r, lookingAlongX(1.5), lazy_rng);
  EXPECT_EQ(eager_rng(), lazy_rng());  // the same two seeds were drawn
  EXPECT_EQ(lazy.left().pixels, eager.left.pixels);
  EXPECT_FALSE(lazy.hasRight());
  EXPECT_EQ(lazy.madeCpuNs(), 0);
  EXPECT_EQ(lazy.right().pixels, eager.right.pixels);
  EXPECT_TRUE(lazy.hasRight());
  EXPECT_GT(lazy.madeCpuNs(), 0);
  const TimeNs made = lazy.madeCpuNs();
  EXPECT_EQ(&lazy.right(), &lazy.right());  // made once
  EXPECT_EQ(lazy.madeCpuNs(), made);
  // a pair made at once is a capture with nothing to make
  const sensors::StereoCapture made_pair(eager);
  EXPECT_TRUE(made_pair.hasRight());
  EXPECT_EQ(made_pair.right().pixels, eager.right.pixels);
  EXPECT_EQ(made_pair.madeCpuNs(), 0);
}

TEST(Renderer, SameInputsSameBytesWithAnyThreadCount) {
  const world::World w = wallAt(2.0, "Lab");
  const Renderer r(w, smallCamera());
  const SE3 T = lookingAlongX(1.2) * makeSE3(rotationFromYaw(0.3), Vec3(0.1, 0, 0));
  sensors::Image8 a, b, c, d;
  r.render(T, 5, a, nullptr, 1);
  r.render(T, 5, b, nullptr, 1);
  r.render(T, 5, c, nullptr, 2);
  r.render(T, 6, d, nullptr, 3);
  EXPECT_EQ(imageHash(a), imageHash(b));
  EXPECT_EQ(imageHash(a), imageHash(c));
  EXPECT_NE(imageHash(a), imageHash(d));  // another noise seed
}

TEST(Renderer, EveryKernelGivesTheSameBytes) {
  // a textured wall and the repeating floor seen at a slant: many mip levels and blends
  world::WorldSpec spec;
  spec.floor_size = 40;
  spec.floor_texture_size = 4;
  spec.walls = {{"front", Vec2(4.0, 0.0), 70.0, 8.0, "Bricks"}};
  const world::World w = world::buildWorld(spec);
  const SE3 T = lookingAlongX(0.3) * makeSE3(rotationFromYaw(0.2), Vec3(0, 0, 0));
  const auto draw = [&](Isa isa, sensors::DepthImage& depth) {
    sensors::Image8 img;
    Renderer(w, smallCamera(), isa).render(T, 9, img, &depth);
    return imageHash(img);
  };
  sensors::DepthImage d0, d1, d2, d3;
  const std::uint64_t baseline = draw(Isa::kBaseline, d0);
  EXPECT_EQ(draw(Isa::kAvx2, d1), baseline);
  EXPECT_EQ(draw(Isa::kAvx512, d2), baseline);
  EXPECT_EQ(draw(Isa::kBest, d3), baseline);
  EXPECT_EQ(d1.z, d0.z);
  EXPECT_EQ(d2.z, d0.z);
  EXPECT_EQ(d3.z, d0.z);
  if (!__builtin_cpu_supports("avx512bw"))
    std::printf("note: no AVX-512 on this CPU, a narrower kernel ran\n");
  if (!__builtin_cpu_supports("avx2"))
    std::printf("note: no AVX2 on this CPU, the baseline kernel ran\n");
}

/// A 2 m x 2 m quad facing the camera at x = `x`, with a one-texel checkerboard of
/// 256 x 256 texels (128 texels per metre), lit by ambient light only.
world::World checkerQuad(double x) {
  world::World w;
  std::vector<std::uint8_t> texels(256 * 256);
  for (int v = 0; v < 256; ++v)
    for (int u = 0; u < 256; ++u)
      texels[static_cast<std::size_t>(v * 256 + u)] = ((u + v) % 2) ? 255 : 0;
  w.textures.push_back(world::Texture::fromLevel0(256, 256, texels, false));
  w.materials.push_back({"checker", 0, 0.5f});
  const auto fx = static_cast<float>(x);
  w.mesh.vertices = {{fx, 1, 0}, {fx, -1, 0}, {fx, -1, 2}, {fx, 1, 2}};
  w.mesh.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  w.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  w.mesh.material = {0, 0};
  w.lighting.ambient = 1.0;
  w.lighting.sun_intensity = 0.0;
  return w;
}

TEST(Renderer, MipLevelFollowsThePixelFootprint) {
  sensors::CameraParams c = smallCamera();
  c.noise_sigma = 0.0;
  const auto centre_stats = [&](double x) {
    const world::World w = checkerQuad(x);
    const Renderer r(w, c);
    sensors::Image8 img;
    r.render(lookingAlongX(1.0), 1, img, nullptr);
    double mean = 0, var = 0;
    int n = 0, lo = 255, hi = 0;
    for (int v = 38; v < 58; ++v) {
      for (int u = 70; u < 90; ++u) {
        const int p = img.pixels[static_cast<std::size_t>(v * img.width + u)];
        mean += p, var += p * p, ++n, lo = std::min(lo, p), hi = std::max(hi, p);
      }
    }
    mean /= n;
    return std::array<double, 3>{mean, std::sqrt(var / n - mean * mean),
                                 static_cast<double>(hi - lo)};
  };
  // near: 0.5 m * 128 / 120 = 0.53 texel per pixel, level 0, the checkerboard shows
  const auto near = centre_stats(0.5);
  EXPECT_GT(near[1], 25.0);
  EXPECT_GT(near[2], 150.0);
  // far: 4 texels per pixel, levels 2-3 are the uniform average; point sampling of
  // level 0 would give 0 or 255
  const auto far = centre_stats(4.0);
  EXPECT_NEAR(far[0], 127.5, 1.5);
  EXPECT_LE(far[2], 2.0);
}

}  // namespace
}  // namespace clb::render
