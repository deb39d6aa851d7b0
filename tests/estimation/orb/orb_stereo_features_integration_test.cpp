// The stereo ORB front end on rendered office images: disparity of the matched features
// against the renderer's own depth, where that depth is unambiguous (no depth edge nearby).

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "clbench/config/config.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/world/world.hpp"
#include "clbench/sensors/camera.hpp"

#include "estimation/rendered_office.hpp"

namespace clb::estimation::orb {
namespace {

/// True when the rendered depth is within 2 % of the centre's over the (2r+1)^2 window:
/// the truth is unambiguous there (no depth edge, where a patch straddles two surfaces).
bool smoothDepth(const sensors::DepthImage& d, int x, int y, int r) {
  if (x < r || y < r || x >= d.width - r || y >= d.height - r) return false;
  const float c = d.z[static_cast<std::size_t>(y * d.width + x)];
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const float z = d.z[static_cast<std::size_t>((y + dy) * d.width + x + dx)];
      if (z <= 0 || std::abs(z - c) > 0.02f * c) return false;
    }
  }
  return true;
}

/// The rendered office and its stereo camera.
using Scene = clb::testing::RenderedOffice;

/// Five views along s1 (corridors, a turn, the office's open part).
const std::vector<Vec3> kViews = {Vec3(9, -5, 180), Vec3(2, -3, 90), Vec3(5, 3, 0),
                                  Vec3(4, -5.5, 0), Vec3(3.5, -6, -90)};

/// The front end without contrast equalization (CLAHE off, FAST threshold 4): the base
/// before orb and gf shared gf's equalization, on which blur and the depth-edge test were
/// measured first.
OrbStereoParams unequalized() {
  OrbStereoParams p;
  p.contrast_clip = 0.0;
  p.fast_threshold = 4;
  return p;
}

SE3 cameraAt(const Vec3& pose) {
  return Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * sensors::defaultLeftCameraMount();
}

/// Stereo matches of the five views, and how many of them are wrong: off by more than
/// 1 px of disparity from every rendered depth within 3 px (so a corner at a depth edge
/// counts as right when it has either surface's depth).
std::pair<int, int> stereoMatchesAndWrong(const Scene& scene, const OrbStereoParams& params) {
  const OrbStereoExtractor extractor(params, scene.camera);
  const double bf = scene.camera.fx() * scene.camera.baseline;
  Rng rng(3);
  int matched = 0, wrong = 0;
  for (const Vec3& pose : kViews) {
    const sensors::StereoImages img = scene.renderer->renderStereo(cameraAt(pose), rng, true);
    const StereoFeatures f = extractor.extract(img.left, img.right);
    for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
      if (f.depth[i] <= 0) continue;
      ++matched;
      const int x = static_cast<int>(std::lround(f.keypoints[i].pt.x)),
                y = static_cast<int>(std::lround(f.keypoints[i].pt.y));
      double e = std::numeric_limits<double>::infinity();
      for (int dy = -3; dy <= 3; ++dy) {
        for (int dx = -3; dx <= 3; ++dx) {
          const int xx = std::clamp(x + dx, 0, img.depth.width - 1),
                    yy = std::clamp(y + dy, 0, img.depth.height - 1);
          const float z = img.depth.z[static_cast<std::size_t>(yy * img.depth.width + xx)];
          if (z > 0) e = std::min(e, std::abs(bf / f.depth[i] - bf / z));
        }
      }
      if (e > 1.0) ++wrong;
    }
  }
  return {matched, wrong};
}

TEST(OrbStereoRendered, TheDepthEdgeTestKeepsWrongDisparitiesFew) {
  const Scene scene;
  // the row search alone (the descriptor matching it replaced had 20 % wrong): the
  // depth-edge test drops matches, and more of the wrong ones than of the right
  for (const auto& [name, with_test] :
       {std::pair{"unequalized", unequalized()}, std::pair{"shipped", OrbStereoParams{}}}) {
    SCOPED_TRACE(name);
    OrbStereoParams no_edge_test = with_test;
    no_edge_test.max_half_disparity_px = 0.0;
    const auto [n_row, wrong_row] = stereoMatchesAndWrong(scene, with_test);
    const auto [n_all, wrong_all] = stereoMatchesAndWrong(scene, no_edge_test);
    std::printf(
        "%s front end: row search + depth-edge test: %d matches, %d wrong; without the test: %d "
        "matches, %d wrong\n",
        name, n_row, wrong_row, n_all, wrong_all);
    EXPECT_LT(n_row, n_all);
    EXPECT_LT(static_cast<double>(wrong_row) / n_row, 0.6 * static_cast<double>(wrong_all) / n_all);
  }
  // without equalization under 10 % wrong (measured 7 %); the shipped base's equalized
  // image has more noise corners, and 11 % of its matches are wrong (a finding, not a bound)
  const auto [n, wrong] = stereoMatchesAndWrong(scene, unequalized());
  EXPECT_LT(wrong, 0.10 * n);
}

/// Corners of `views` with an unambiguous rendered depth, and how many of them are found
/// again after 10 cm and 1 deg of motion: within 2 px (times the level's scale) on a
/// neighbouring level. Only corners in image rows [row_min, row_max] count.
struct Repeatability {
  int seen = 0, again = 0;
  double ratio() const { return static_cast<double>(again) / std::max(seen, 1); }
};

Repeatability repeatableCorners(const Scene& scene, const OrbStereoParams& p,
                                const std::vector<Vec3>& views, double row_min = 0.0,
                                double row_max = 1e9) {
  const OrbStereoExtractor extractor(p, scene.camera);
  Rng rng(3);
  Repeatability out;
  for (const Vec3& pose : views) {
    const SE3 T_w_a = cameraAt(pose);
    const SE3 T_w_b = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() *
                      Pose2{0.1, 0.0, degToRad(1.0)}.toSE3() * sensors::defaultLeftCameraMount();
    const sensors::StereoImages a = scene.renderer->renderStereo(T_w_a, rng, true);
    const sensors::StereoImages b = scene.renderer->renderStereo(T_w_b, rng, false);
    const StereoFeatures fa = extractor.detectLeft(a.left), fb = extractor.detectLeft(b.left);
    const SE3 T_b_a = T_w_b.inverse() * T_w_a;
    for (const cv::KeyPoint& k : fa.keypoints) {
      if (k.pt.y < row_min || k.pt.y > row_max) continue;
      const int x = static_cast<int>(std::lround(k.pt.x)),
                y = static_cast<int>(std::lround(k.pt.y));
      if (!smoothDepth(a.depth, x, y, 2)) continue;
      const double z = a.depth.z[static_cast<std::size_t>(y * a.depth.width + x)];
      const Vec3 p_b = T_b_a * Vec3((k.pt.x - scene.camera.cx()) * z / scene.camera.fx(),
                                    (k.pt.y - scene.camera.cy()) * z / scene.camera.fy(), z);
      const double u = scene.camera.fx() * p_b.x() / p_b.z() + scene.camera.cx(),
                   v = scene.camera.fy() * p_b.y() / p_b.z() + scene.camera.cy();
      if (u < 20 || v < 20 || u > scene.camera.width - 20 || v > scene.camera.height - 20) continue;
      ++out.seen;
      const double r = 2.0 * std::pow(p.scale_factor, k.octave);
      out.again +=
          std::any_of(fb.keypoints.begin(), fb.keypoints.end(), [&](const cv::KeyPoint& kb) {
            return std::abs(kb.octave - k.octave) <= 1 && std::hypot(kb.pt.x - u, kb.pt.y - v) <= r;
          });
    }
  }
  return out;
}

TEST(OrbStereoRendered, BlurMakesTheCornersRepeatable) {
  // a corner with an unambiguous rendered depth, seen again after 10 cm and 1 deg of
  // motion: found again within 2 px (times its level's scale) on a neighbouring level?
  const Scene scene;
  auto repeatability = [&](OrbStereoParams p, double blur_sigma_px) {
    p.blur_sigma_px = blur_sigma_px;
    return repeatableCorners(scene, p, kViews).ratio();
  };
  const double blur = OrbStereoParams{}.blur_sigma_px;
  const double raw = repeatability(unequalized(), 0.0),
               blurred = repeatability(unequalized(), blur);
  const double shipped_raw = repeatability(OrbStereoParams{}, 0.0),
               shipped = repeatability(OrbStereoParams{}, blur);
  std::printf(
      "corners found again: unequalized %.0f %% without blur, %.0f %% with it; shipped base "
      "(equalized) %.0f %% and %.0f %%\n",
      100 * raw, 100 * blurred, 100 * shipped_raw, 100 * shipped);
  EXPECT_LT(raw, 0.35);  // most raw corners come from the pixel noise
  EXPECT_GT(blurred, 0.55);
  // equalization brings out noise corners with the texture (see the dark wall's test):
  // fewer of all are found again, but the blur still doubles the share
  EXPECT_GT(shipped, 2.0 * shipped_raw);
}

TEST(OrbStereoRendered, EqualizationFindsTheDarkWallsCorners) {
  // l1's dark wall, where gf's tracking thinned out to 20-40 inliers: its texture is a few
  // grey levels deep, and FAST finds almost nothing on it unless the contrast is equalized
  // first. The wall fills the image above row 215 in these views; corners above row 200
  // count, found again after 10 cm and 1 deg of motion.
  const Scene scene;
  const std::vector<Vec3> wall = {Vec3(-4.0, -7.3, -46), Vec3(-4.8, -6.5, -60)};
  const OrbStereoParams plain = unequalized();
  const OrbStereoParams equalized;  // the shipped base: CLAHE clip 2, FAST threshold 8
  const Repeatability a = repeatableCorners(scene, plain, wall, 0.0, 200.0);
  const Repeatability b = repeatableCorners(scene, equalized, wall, 0.0, 200.0);
  std::printf("dark wall corners found again: %d of %d plain, %d of %d equalized\n", a.again,
              a.seen, b.again, b.seen);
  const Repeatability c = repeatableCorners(scene, plain, kViews),
                      d = repeatableCorners(scene, equalized, kViews);
  std::printf("s1's views: %d of %d plain, %d of %d equalized\n", c.again, c.seen, d.again, d.seen);
  // measured 66 of 424 against 3 of 13: many more corners to track on the wall, though
  // most of the new ones are pixel noise the equalization brought out with the texture
  EXPECT_GT(b.again, 5 * std::max(a.again, 4));
  // and on s1's ordinary views more repeatable corners too (measured 438 of 1262 against
  // 354 of 555), though a smaller share of all
  EXPECT_GT(d.again, c.again);
}

TEST(OrbStereoRendered, DepthMatchesTheRenderedDepth) {
  const std::string configs = std::string(CLBENCH_SOURCE_DIR) + "/configs";
  world::WorldSpec spec;
  config::loadFile(configs + "/worlds/office.yaml", spec);
  sensors::CameraParams camera;
  config::loadFile(configs + "/cameras/stereo_vi.yaml", camera);
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  const OrbStereoExtractor extractor(OrbStereoParams{}, camera);
  Rng rng(3);
  int views = 0;
  std::vector<double> pooled;  // disparity errors (px) of all views
  for (const Vec3& pose : {Vec3(9, -5, 180), Vec3(2, -3, 90), Vec3(5, 3, 0)}) {
    const SE3 T_w_cl =
        Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * sensors::defaultLeftCameraMount();
    const sensors::StereoImages img = renderer.renderStereo(T_w_cl, rng, true);
    const StereoFeatures f = extractor.extract(img.left, img.right);
    std::vector<double> rel;
    for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
      if (f.depth[i] <= 0) continue;
      const int x = static_cast<int>(std::lround(f.keypoints[i].pt.x)),
                y = static_cast<int>(std::lround(f.keypoints[i].pt.y));
      const float truth = img.depth.z[static_cast<std::size_t>(y * img.depth.width + x)];
      if (truth <= 0 || !smoothDepth(img.depth, x, y, 3)) continue;
      // disparity error in pixels: depth error grows with depth squared, disparity's does not
      const double bf = camera.fx() * camera.baseline;
      rel.push_back(std::abs(bf / f.depth[i] - bf / truth));
    }
    ASSERT_GE(rel.size(), 5u) << "pose " << pose.transpose();
    std::sort(rel.begin(), rel.end());
    pooled.insert(pooled.end(), rel.begin(), rel.end());
    std::printf(
        "view %d: %zu keypoints, %d stereo matches, %zu on smooth depth, median disparity error "
        "%.3f px\n",
        views++, f.keypoints.size(), f.matched, rel.size(), rel[rel.size() / 2]);
  }
  // pooled over the views: the long corridor of the first view (disparities of 2-4 px on
  // low-contrast walls) is the hardest, with a median near 0.5 px on its own
  std::sort(pooled.begin(), pooled.end());
  EXPECT_LT(pooled[pooled.size() / 2], 0.25);
  EXPECT_LT(pooled[pooled.size() * 3 / 4], 0.6);
}
}  // namespace
}  // namespace clb::estimation::orb
