// The stereo ORB front end on rendered office images: disparity of the matched features
// against the renderer's own depth, where that depth is unambiguous (no depth edge nearby).
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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

namespace clb::estimation::orb {
namespace {
TEST(OrbStereoRendered, DiagEdges) {
  const std::string configs = std::string(CLBENCH_SOURCE_DIR) + "/configs";
  world::WorldSpec spec;
  config::loadFile(configs + "/worlds/office.yaml", spec);
  render::CameraParams camera;
  config::loadFile(configs + "/cameras/stereo_vi.yaml", camera);
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  for (double half : {1.0}) {
    for (int mode : {10, 11, 20, 21}) {
    const int fast = 7;
    OrbStereoParams p;
    p.fast_threshold = fast; p.blur_sigma_px = mode >= 20 ? 1.2 : 0.0; p.max_hamming = 80; p.uniqueness_ratio = mode % 3 == 0 ? 0.9 : mode % 3 == 1 ? 0.7 : 0.5; p.min_ncc = mode >= 13 ? 0.8 : 0.0; p.max_half_disparity_px = half; p.matching = mode ? StereoMatching::kRowSearch : StereoMatching::kDescriptor;
    const OrbStereoExtractor extractor(p, camera);
    Rng rng(3);
    int kps = 0, matched = 0, edge = 0, bad = 0; int hist[5] = {0,0,0,0,0};
    for (const Vec3& pose : {Vec3(9, -5, 180), Vec3(2, -3, 90), Vec3(5, 3, 0), Vec3(4, -5.5, 0), Vec3(3.5, -6, -90)}) {
      const SE3 T_w_cl = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * render::defaultLeftCameraMount();
      const render::StereoImages img = renderer.renderStereo(T_w_cl, rng, true);
      const StereoFeatures f = extractor.extract(img.left, img.right);
      kps += f.keypoints.size();
      for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
        if (f.depth[i] <= 0) continue;
        ++matched;
        const int x = static_cast<int>(std::lround(f.keypoints[i].pt.x)), y = static_cast<int>(std::lround(f.keypoints[i].pt.y));
        const float truth = img.depth.z[static_cast<std::size_t>(y * img.depth.width + x)];
        if (!smoothDepth(img.depth, x, y, 3)) ++edge;
        const double bf = camera.fx() * camera.baseline;
        double e = truth <= 0 ? 99 : std::abs(bf / f.depth[i] - bf / truth);
        for (int dy = -3; dy <= 3; ++dy) for (int dx = -3; dx <= 3; ++dx) {
          const int xx = std::clamp(x + dx, 0, img.depth.width - 1), yy = std::clamp(y + dy, 0, img.depth.height - 1);
          const float t2 = img.depth.z[static_cast<std::size_t>(yy * img.depth.width + xx)];
          if (t2 > 0) e = std::min(e, std::abs(bf / f.depth[i] - bf / t2));
        }
        if (e > 1.0) ++bad;
        hist[e < 0.5 ? 0 : e < 1 ? 1 : e < 2 ? 2 : e < 5 ? 3 : 4]++;
      }
    }
    std::printf("mode %d half %.1f fast %d: %d keypoints, %d matched, %d at depth edges, %d off by > 1 px disparity; hist %d %d %d %d %d\n", mode, half, fast, kps, matched, edge, bad, hist[0], hist[1], hist[2], hist[3], hist[4]);
    }
  }
}
}  // namespace
}  // namespace clb::estimation::orb

namespace clb::estimation::orb {
namespace {
TEST(OrbStereoRendered, DiagDescriptors) {
  const std::string configs = std::string(CLBENCH_SOURCE_DIR) + "/configs";
  world::WorldSpec spec;
  config::loadFile(configs + "/worlds/office.yaml", spec);
  render::CameraParams camera;
  config::loadFile(configs + "/cameras/stereo_vi.yaml", camera);
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  for (double sigma : {0.0, 0.8, 1.2}) for (int fast : {7, 12, 20}) {
  OrbStereoParams p;
  p.fast_threshold = fast; p.features = 2000;
  const OrbStereoExtractor extractor(p, camera);
  Rng rng(3);
  auto blur = [&](render::Image8 im) { if (sigma > 0) { cv::Mat m(im.height, im.width, CV_8UC1, im.pixels.data()); cv::GaussianBlur(m, m, cv::Size(0, 0), sigma); } return im; };
  std::vector<int> dtrue, dsecond; int found = 0, total = 0, ratio_ok = 0; std::size_t kp_total = 0;
  for (const Vec3& pose : {Vec3(9, -5, 180), Vec3(2, -3, 90), Vec3(5, 3, 0), Vec3(4, -5.5, 0), Vec3(3.5, -6, -90)}) {
    const SE3 T_w_a = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * render::defaultLeftCameraMount();
    const SE3 T_w_b = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * Pose2{0.1, 0.0, degToRad(1.0)}.toSE3() * render::defaultLeftCameraMount();
    const render::StereoImages A = renderer.renderStereo(T_w_a, rng, true);
    const render::StereoImages B = renderer.renderStereo(T_w_b, rng, true);
    const StereoFeatures fa = extractor.detectLeft(blur(A.left)), fb = extractor.detectLeft(blur(B.left)); kp_total += fa.keypoints.size();
    for (std::size_t i = 0; i < fa.keypoints.size(); ++i) {
      const auto& k = fa.keypoints[i];
      const int x = std::lround(k.pt.x), y = std::lround(k.pt.y);
      if (!smoothDepth(A.depth, x, y, 2)) continue;
      const double z = A.depth.z[y * A.depth.width + x];
      const Vec3 pc((k.pt.x - camera.cx()) * z / camera.fx(), (k.pt.y - camera.cy()) * z / camera.fy(), z);
      const Vec3 pb = (T_w_b.inverse() * T_w_a) * pc;
      const double u = camera.fx() * pb.x() / pb.z() + camera.cx(), v = camera.fy() * pb.y() / pb.z() + camera.cy();
      if (u < 20 || v < 20 || u > camera.width - 20 || v > camera.height - 20) continue;
      ++total;
      int best_true = 256, best_other = 256; double near_px = 99;
      const double s = std::pow(1.2, k.octave);
      for (std::size_t j = 0; j < fb.keypoints.size(); ++j) {
        const auto& kb = fb.keypoints[j];
        if (std::abs(kb.octave - k.octave) > 1) continue;
        const double dd = std::hypot(kb.pt.x - u, kb.pt.y - v);
        if (dd > 10 * s) continue;
        const int h = cv::norm(fa.descriptors.row(i), fb.descriptors.row(j), cv::NORM_HAMMING);
        if (dd < 2.0 * s) { if (h < best_true) { best_true = h; near_px = std::min(near_px, dd); } }
        else if (h < best_other) best_other = h;
      }
      if (best_true < 256) { ++found; dtrue.push_back(best_true); dsecond.push_back(best_other); if (best_true <= 100 && best_true < 0.85 * best_other) ++ratio_ok; }
    }
  }
  std::sort(dtrue.begin(), dtrue.end()); std::sort(dsecond.begin(), dsecond.end());
  std::printf("sigma %.1f fast %d: %zu keypoints; with smooth depth in view: %d; re-detected within 2 px: %d; ratio test passes: %d\n", sigma, fast, kp_total, total, found, ratio_ok);
  std::printf("true-match hamming p10 %d p50 %d p90 %d; best other in radius p10 %d p50 %d p90 %d\n", dtrue[dtrue.size()/10], dtrue[dtrue.size()/2], dtrue[dtrue.size()*9/10], dsecond[dsecond.size()/10], dsecond[dsecond.size()/2], dsecond[dsecond.size()*9/10]);
  }
}
}  // namespace
}  // namespace clb::estimation::orb
