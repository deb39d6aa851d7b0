#include "clbench/render/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "clbench/render/image_io.hpp"

namespace clb::render {
namespace {

/// A camera at (0, 0, h) looking along world +x.
SE3 lookingAlongX(double h) {
  return makeSE3(Mat3(defaultLeftCameraMount().linear()), Vec3(0, 0, h));
}

CameraParams smallCamera() {
  CameraParams c;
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
  Image8 img;
  DepthImage depth;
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
  CameraParams c = smallCamera();
  c.clip_far = 2.0;  // the wall is beyond the far clip: all background
  c.noise_sigma = 0.0;
  const Renderer r(w, c);
  Image8 img;
  DepthImage depth;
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
  CameraParams c = smallCamera();
  c.clip_far = 1.0;  // only background
  const Renderer r(w, c);
  Image8 img;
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
  CameraParams c;  // the reference intrinsics
  c.noise_sigma = 0.0;
  const Renderer r(w, c);
  Rng rng(1);
  const StereoImages s = r.renderStereo(lookingAlongX(1.5), rng, false);
  const double expected = c.fx() * c.baseline / z;  // 13.54 px
  // block matching of patches along the rows, with a parabola through the best cost
  const auto px = [&](const Image8& im, int u, int v) {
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
      const double cm = cost[static_cast<std::size_t>(best - 1)], c0 = cost[static_cast<std::size_t>(best)],
                   cp = cost[static_cast<std::size_t>(best + 1)];
      const double sub = best + 0.5 * (cm - cp) / (cm - 2 * c0 + cp);
      EXPECT_NEAR(sub, expected, 0.5) << "at " << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(Renderer, SameInputsSameBytesWithAnyThreadCount) {
  const world::World w = wallAt(2.0, "Lab");
  const Renderer r(w, smallCamera());
  const SE3 T = lookingAlongX(1.2) * makeSE3(rotationFromYaw(0.3), Vec3(0.1, 0, 0));
  Image8 a, b, c, d;
  r.render(T, 5, a, nullptr, 1);
  r.render(T, 5, b, nullptr, 1);
  r.render(T, 5, c, nullptr, 2);
  r.render(T, 6, d, nullptr, 3);
  EXPECT_EQ(imageHash(a), imageHash(b));
  EXPECT_EQ(imageHash(a), imageHash(c));
  EXPECT_NE(imageHash(a), imageHash(d));  // another noise seed
}

TEST(Renderer, TextureIsSampledThroughTheMipChain) {
  // the wall far away: its mean brightness must stay that of the near view (a mip chain
  // averages; point sampling at the wrong level would alias but keep the mean)
  const world::World w = wallAt(1.0, "Bricks");
  CameraParams c = smallCamera();
  c.noise_sigma = 0.0;
  const Renderer r(w, c);
  Image8 near_img, far_img;
  r.render(lookingAlongX(1.5), 1, near_img, nullptr);
  // far: the same wall seen from 8 m covers the centre of the image; its texture is
  // minified about 8x and must come out smooth (low pixel-to-pixel variation)
  world::WorldSpec spec;
  spec.floor_size = 0;
  spec.walls = {{"front", Vec2(8.075, 0.0), 90.0, 40.0, "Bricks"}};
  const world::World wf = world::buildWorld(spec);
  const Renderer rf(wf, c);
  rf.render(lookingAlongX(1.5), 1, far_img, nullptr);
  const auto gradient = [](const Image8& im) {
    double g = 0;
    for (int v = 30; v < 66; ++v)
      for (int u = 40; u < 120; ++u)
        g += std::abs(im.pixels[static_cast<std::size_t>(v * im.width + u)] -
                      im.pixels[static_cast<std::size_t>(v * im.width + u + 1)]);
    return g / (36.0 * 80.0);
  };
  EXPECT_GT(gradient(near_img), 2.0);
  EXPECT_LT(gradient(far_img), gradient(near_img));
}

}  // namespace
}  // namespace clb::render
