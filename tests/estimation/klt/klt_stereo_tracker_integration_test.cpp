// The stereo KLT front end on rendered office images along the start of s1 at 1 m/s, 30 Hz,
// with the true inter-frame rotation standing in for the integrated gyro. Checked against
// the renderer's depth: the stereo disparity, and each frame-to-frame track against the
// previous feature's 3-D point moved by the true camera motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "clbench/config/config.hpp"
#include "clbench/control/desired_trajectory.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/world/world.hpp"

namespace clb::estimation::klt {
namespace {

/// The rendered depth at pixel p if it is within 2 % over the surrounding 7 x 7 window
/// (no depth edge, where a patch straddles two surfaces); else 0.
double smoothDepth(const sensors::DepthImage& d, const Vec2& p) {
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y())),
            r = 3;
  if (x < r || y < r || x >= d.width - r || y >= d.height - r) return 0.0;
  const float c = d.z[static_cast<std::size_t>(y * d.width + x)];
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const float z = d.z[static_cast<std::size_t>((y + dy) * d.width + x + dx)];
      if (z <= 0 || std::abs(z - c) > 0.02f * c) return 0.0;
    }
  }
  return c;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(KltStereoRendered, TracksAlongS1AgreeWithTheRenderedGeometry) {
  const std::string configs = std::string(CLBENCH_SOURCE_DIR) + "/configs";
  world::WorldSpec spec;
  config::loadFile(configs + "/worlds/office.yaml", spec);
  sensors::CameraParams camera;
  config::loadFile(configs + "/cameras/stereo_vi.yaml", camera);
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  const control::DesiredTrajectory desired = control::makeDesiredTrajectory(
      control::loadTrajectorySpec("s1", configs), 1.0, control::ControllerParams{});
  StereoKltTracker tracker(KltParams{}, camera);
  Rng noise(5);
  const double bf = camera.fx() * camera.baseline;
  const RateSchedule frames(camera.rate_hz, 0);
  const int n_frames = 120;  // 4 s: the robot accelerates and starts its first turn

  std::vector<double> disparity_error, track_error, features, stereo, length;
  int rejected_edge = 0;
  SE3 T_w_prev = SE3::Identity();
  sensors::DepthImage prev_depth;
  std::map<std::uint64_t, Vec2> prev_px;
  for (int k = 0; k < n_frames; ++k) {
    const Pose2 b = desired.reference.desired(frames.at(k)).T_w_b;
    const SE3 T_w_cl =
        sensors::basePoseOnFloor(b.x, b.y, b.theta) * sensors::defaultLeftCameraMount();
    const sensors::StereoImages img = renderer.renderStereo(T_w_cl, noise, true);
    const Mat3 R_cprev_ccur = T_w_prev.linear().transpose() * T_w_cl.linear();
    const TrackedFrame f = tracker.track(img.left, img.right, k == 0 ? nullptr : &R_cprev_ccur);
    const SE3 T_ccur_cprev = T_w_cl.inverse() * T_w_prev;
    double sum_length = 0;
    for (const FeatureObservation& o : f.features) {
      sum_length += o.track_length;
      const double z = smoothDepth(img.depth, o.left_px);
      if (o.has_right && z > 0)
        disparity_error.push_back(std::abs(o.left_px.x() - o.right_px.x() - bf / z));
      // the previous position's 3-D point, moved by the true motion, projected
      const auto it = prev_px.find(o.id);
      if (it == prev_px.end()) continue;
      const double z_prev = smoothDepth(prev_depth, it->second);
      if (z_prev <= 0) continue;
      const Vec3 p_prev = z_prev * tracker.normalized(it->second).homogeneous();
      track_error.push_back(
          (sensors::projectPoint(camera, T_ccur_cprev * p_prev) - o.left_px).norm());
    }
    rejected_edge += f.stats.rejected_edge;
    features.push_back(static_cast<double>(f.features.size()));
    stereo.push_back(static_cast<double>(f.stats.stereo_matched));
    length.push_back(f.features.empty() ? 0.0
                                        : sum_length / static_cast<double>(f.features.size()));
    prev_px.clear();
    for (const FeatureObservation& o : f.features) prev_px[o.id] = o.left_px;
    prev_depth = img.depth;
    T_w_prev = T_w_cl;
  }
  std::printf(
      "%d frames: features per frame median %.0f (min %.0f), stereo matches median %.0f (min "
      "%.0f), "
      "mean track length median %.1f\n",
      n_frames, quantile(features, 0.5), quantile(features, 0.0), quantile(stereo, 0.5),
      quantile(stereo, 0.0), quantile(length, 0.5));
  std::printf("disparity error vs rendered depth: %zu matches, median %.3f px, 90%% %.3f px\n",
              disparity_error.size(), quantile(disparity_error, 0.5),
              quantile(disparity_error, 0.9));
  std::printf(
      "track error vs true motion: %zu tracks, median %.3f px, 90%% %.3f px, 99%% %.3f px\n",
      track_error.size(), quantile(track_error, 0.5), quantile(track_error, 0.9),
      quantile(track_error, 0.99));
  std::printf("tracks ended on an edge (corner ratio below %.2f): %d\n",
              KltParams{}.min_corner_ratio, rejected_edge);
  // measured (default parameters): features min 79, stereo median 91, track length 18.8;
  // disparity error median 0.14 px, 90 % 0.85 px; track error median 0.27 px, 90 % 0.87 px;
  // 301 tracks ended on an edge. Without the corner-ratio test (min_corner_ratio 0):
  // features min 103, stereo median 99, track length 22, disparity error 90 % 1.37 px,
  // track error 90 % 0.95 px. The errors come from the 2 % pixel noise on low-contrast
  // surfaces: without noise the medians are 0.06 and 0.05 px
  EXPECT_GT(rejected_edge, 0);  // the office's wall edges against the sky strip
  EXPECT_GE(quantile(features, 0.0), 70.0);
  EXPECT_GE(quantile(stereo, 0.5), 70.0);
  EXPECT_GE(quantile(length, 0.5), 10.0);
  EXPECT_LT(quantile(disparity_error, 0.5), 0.25);
  EXPECT_LT(quantile(disparity_error, 0.9), 2.0);
  EXPECT_LT(quantile(track_error, 0.5), 0.4);
  EXPECT_LT(quantile(track_error, 0.9), 1.5);
}

}  // namespace
}  // namespace clb::estimation::klt
