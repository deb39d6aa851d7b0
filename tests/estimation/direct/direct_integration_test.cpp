// The direct estimator on rendered office images: sparse image alignment of two frames at
// known poses, and a short closed-loop episode on s1.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "clbench/config/config.hpp"
#include "clbench/estimation/direct/sparse_alignment.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/world/world.hpp"

namespace clb::estimation::direct {
namespace {

const std::string kConfigs = std::string(CLBENCH_SOURCE_DIR) + "/configs";

/// True when the rendered depth is within 2 % of the centre's over the (2r+1)^2 window.
bool smoothDepth(const sensors::DepthImage& d, int x, int y, int r) {
  const float c = d.z[static_cast<std::size_t>(y * d.width + x)];
  if (c <= 0) return false;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const float z = d.z[static_cast<std::size_t>((y + dy) * d.width + x + dx)];
      if (z <= 0 || std::abs(z - c) > 0.02f * c) return false;
    }
  }
  return true;
}

/// Renders two office frames 3 cm / 0.6 deg apart, seeds the patches with the rendered
/// depth and aligns them from a zero-motion guess; returns the worst translation (mm) and
/// rotation (deg) errors over the views.
std::pair<double, double> alignRenderedPairs(double noise_sigma) {
  world::WorldSpec spec;
  config::loadFile(kConfigs + "/worlds/office.yaml", spec);
  sensors::CameraParams camera;
  config::loadFile(kConfigs + "/cameras/stereo_vi.yaml", camera);
  camera.noise_sigma = noise_sigma;
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  Rng rng(5);
  const SE3 T_b_cl = sensors::defaultLeftCameraMount();
  int views = 0;
  double worst_mm = 0.0, worst_deg = 0.0;
  for (const Vec3& pose : {Vec3(2, -3, 90), Vec3(9, -5, 180)}) {
    const SE3 T_w_a = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() * T_b_cl;
    // the robot moves 3 cm forward, 1 cm to the left and turns 0.6 deg, as in one frame at 1 m/s
    const SE3 T_w_b = Pose2{pose.x(), pose.y(), degToRad(pose.z())}.toSE3() *
                      Pose2{0.03, 0.01, degToRad(0.6)}.toSE3() * T_b_cl;
    const sensors::StereoImages a = renderer.renderStereo(T_w_a, rng, true);
    const sensors::StereoImages b = renderer.renderStereo(T_w_b, rng, false);
    Pyramid ref, cur;
    buildPyramid(a.left, 4, ref);
    buildPyramid(b.left, 4, cur);
    // seed: the highest-gradient pixel of each 32 px cell (gradients of pyramid level 1, where
    // the pixel noise is low), off depth edges, with the rendered depth
    std::vector<AlignmentPoint> points;
    const cv::Mat& img = ref.levels[1];
    constexpr int kMinGrad = 6, kCell = 16;
    for (int cy = 0; cy + kCell <= img.rows; cy += kCell) {
      for (int cx = 0; cx + kCell <= img.cols; cx += kCell) {
        int best = 0, bx = -1, by = -1;
        for (int y = std::max(cy, 4); y < std::min(cy + kCell, img.rows - 4); ++y) {
          for (int x = std::max(cx, 4); x < std::min(cx + kCell, img.cols - 4); ++x) {
            const int g =
                std::abs(img.at<std::uint8_t>(y, x + 1) - img.at<std::uint8_t>(y, x - 1)) +
                std::abs(img.at<std::uint8_t>(y + 1, x) - img.at<std::uint8_t>(y - 1, x));
            if (g > best && smoothDepth(a.depth, 2 * x, 2 * y, 5)) {
              best = g;
              bx = 2 * x;
              by = 2 * y;
            }
          }
        }
        if (bx < 0 || best < kMinGrad) continue;
        const double z = a.depth.z[static_cast<std::size_t>(by * camera.width + bx)];
        points.push_back({Vec2(bx, by), z * Vec3((bx - camera.cx()) / camera.fx(),
                                                 (by - camera.cy()) / camera.fy(), 1.0)});
      }
    }
    EXPECT_GE(points.size(), 40u) << "view " << pose.transpose();
    SparseAligner aligner(camera);
    SE3 T_cur_ref = SE3::Identity();  // no prior: the motion is found from the images alone
    const AlignmentResult r = aligner.align(
        ref, cur, points, {.max_level = 3, .min_level = 0, .iterations = 30}, T_cur_ref);
    EXPECT_TRUE(r.converged) << "view " << pose.transpose();
    const SE3 err = T_cur_ref * (T_w_b.inverse() * T_w_a).inverse();
    const double err_mm = err.translation().norm() * 1e3,
                 err_deg = radToDeg(Eigen::AngleAxisd(err.linear()).angle());
    std::printf("noise %.3f view %d: %zu patches, rms %.2f, error %.3f mm %.4f deg\n", noise_sigma,
                views++, points.size(), r.rms, err_mm, err_deg);
    worst_mm = std::max(worst_mm, err_mm);
    worst_deg = std::max(worst_deg, err_deg);
  }
  return {worst_mm, worst_deg};
}

TEST(DirectRendered, SparseAlignmentRecoversAKnownSmallMotionWithoutPixelNoise) {
  const auto [mm, deg] = alignRenderedPairs(0.0);
  EXPECT_LT(mm, 1.0);
  EXPECT_LT(deg, 0.05);
}

TEST(DirectRendered, SparseAlignmentWithTheCamerasPixelNoise) {
  // 2 % of full scale (5 gray levels) on the low-contrast office textures: measured worst
  // about 2 mm and 0.03 deg, short of the 1 mm target (docs/estimators/direct.md)
  const auto [mm, deg] = alignRenderedPairs(0.02);
  EXPECT_LT(mm, 3.0);
  EXPECT_LT(deg, 0.05);
}

TEST(DirectEpisode, ClosedLoopOnS1TracksTheTrajectory) {
  // 22 s of s1 (about a third of the loop, two turns) steered by the estimate
  const sim::Experiment e = sim::loadExperiment("default",
                                                {"estimator=direct", "latency=constant_30ms",
                                                 "trajectory=s1", "estimator.start_duration_s=2"},
                                                kConfigs);
  const sim::EpisodeRecord rec =
      sim::runEpisode(e, {.progress = false, .stop_ns = fromSeconds(24.0)});
  const nlohmann::json s = sim::summarize(e, rec);
  std::printf("tracking %s\nestimation %s\n", s["tracking"].dump().c_str(),
              s["estimation"].dump().c_str());
  EXPECT_TRUE(rec.failure.empty()) << rec.failure;
  for (const auto& p : rec.estimate) ASSERT_TRUE(p.T_w_b.matrix().allFinite());
  // valid estimates at the control rate over the 22 s (the track-loss ratio counts the whole
  // planned s1)
  EXPECT_GT(rec.estimate.size(), 2000u);
  EXPECT_LT(s["tracking"]["rmse_m"].get<double>(), 0.25);
  EXPECT_LT(s["estimation"]["rmse_m"].get<double>(), 0.25);
}

}  // namespace
}  // namespace clb::estimation::direct
