// The stereo ORB front end on rendered office images: disparity of the matched features
// against the renderer's own depth, where that depth is unambiguous (no depth edge nearby).
#include <gtest/gtest.h>

#include "clbench/config/config.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/world/world.hpp"

namespace clb::estimation::orb {
namespace {

/// True when the rendered depth is within 2 % of the centre's over the (2r+1)^2 window:
/// the truth is unambiguous there (no depth edge, where a patch straddles two surfaces).
bool smoothDepth(const render::DepthImage& d, int x, int y, int r) {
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

TEST(OrbStereoRendered, DepthMatchesTheRenderedDepth) {
  const std::string configs = std::string(CLBENCH_SOURCE_DIR) + "/configs";
  world::WorldSpec spec;
  config::loadFile(configs + "/worlds/office.yaml", spec);
  render::CameraParams camera;
  config::loadFile(configs + "/cameras/stereo_vi.yaml", camera);
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  const OrbStereoExtractor extractor(OrbStereoParams{}, camera);
  Rng rng(3);
  int views = 0;
  std::vector<double> pooled;  // disparity errors (px) of all views
  for (const Vec3& pose : {Vec3(9, -5, 180), Vec3(2, -3, 90), Vec3(5, 3, 0)}) {
    const SE3 T_w_cl = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * render::defaultLeftCameraMount();
    const render::StereoImages img = renderer.renderStereo(T_w_cl, rng, true);
    const StereoFeatures f = extractor.extract(img.left, img.right);
    std::vector<double> rel;
    for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
      if (f.depth[i] <= 0) continue;
      const int x = static_cast<int>(std::lround(f.keypoints[i].pt.x)), y = static_cast<int>(std::lround(f.keypoints[i].pt.y));
      const float truth = img.depth.z[static_cast<std::size_t>(y * img.depth.width + x)];
      if (truth <= 0 || !smoothDepth(img.depth, x, y, 3)) continue;
      // disparity error in pixels: depth error grows with depth squared, disparity's does not
      const double bf = camera.fx() * camera.baseline;
      rel.push_back(std::abs(bf / f.depth[i] - bf / truth));
    }
    ASSERT_GE(rel.size(), 5u) << "pose " << pose.transpose();
    std::sort(rel.begin(), rel.end());
    pooled.insert(pooled.end(), rel.begin(), rel.end());
    std::printf("view %d: %zu keypoints, %d stereo matches, %zu on smooth depth, median disparity error %.3f px\n",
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
