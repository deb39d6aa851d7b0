// Is the stereo ORB front end's motion estimate biased? Along s1 every 0.2 m, a map from
// one stereo frame at the true pose, the left keypoints of a frame 0.5 m on, pose-only
// optimization (monocular, as gf tracks before lazy stereo): the mean error of the
// recovered camera position per axis over the views, with the map's depth from stereo and
// from the renderer. What it measured (docs/estimators/orb.md, "Height drift"): the
// camera comes out 8 mm too high per 0.5 m with either depth, 3 mm without the blur and
// the pixel noise: the bias is in the keypoint positions, not in the stereo depth. And
// 3.4 mm short forward with the stereo depth (0.7 %, the scale the estimators drive
// with), 0.05 mm with the rendered one, 0.15 mm with the stereo depth of only the points
// whose stereo and rendered depths agree within 5 %: the forward bias comes from the
// points whose stereo depth is off, most of them next to a depth edge ("Scale").
// The bounds hold the measured figures, so a change that makes it worse shows here.
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "clbench/config/config.hpp"
#include "clbench/control/desired_trajectory.hpp"
#include "clbench/estimation/orb/optimization.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/world/world.hpp"

#include "estimation/rendered_office.hpp"

namespace clb::estimation::orb {
namespace {

using Scene = clb::testing::RenderedOffice;

Descriptor descriptorOf(const StereoFeatures& f, std::size_t i) {
  Descriptor d;
  std::memcpy(d.data(), f.descriptors.ptr(static_cast<int>(i)), sizeof(Descriptor));
  return d;
}

/// kAgreeing: the stereo depth of the points whose stereo and rendered depths agree within
/// 5 % (the rendered depth's points)
enum class DepthSource { kStereo, kRendered, kAgreeing };

TEST(OrbMotionBias, ForwardMotionAlongS1) {
  const Scene scene;
  const OrbParams params;
  const OrbStereoExtractor extractor(params.stereo, scene.camera);
  const control::TrajectorySpec spec =
      control::loadTrajectorySpec("s1", std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs");
  const control::HermitePath path(control::worldWaypoints(spec), 20.0);
  auto poseAt = [&](double s) {
    const Vec2 p = path.point(s), t = path.unitTangent(s);
    return Pose2{p.x(), p.y(), std::atan2(t.y(), t.x())}.toSE3() *
           sensors::defaultLeftCameraMount();
  };
  const double step = 0.5, every = 0.2;
  Rng rng(5);
  for (DepthSource source :
       {DepthSource::kStereo, DepthSource::kRendered, DepthSource::kAgreeing}) {
    Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero(), rot_sum = Vec3::Zero();
    int n = 0;
    double qu[4] = {0, 0, 0, 0}, qv[4] = {0, 0, 0, 0};
    int qn[4] = {0, 0, 0, 0};
    double du[3] = {0, 0, 0}, dv[3] = {0, 0, 0};
    int dn[3] = {0, 0, 0};
    for (double s = 0.5; s + step < path.length(); s += every) {
      const SE3 T_w_a = poseAt(s), T_w_b = poseAt(s + step);
      const sensors::StereoImages a = scene.renderer->renderStereo(T_w_a, rng, true);
      const sensors::StereoImages b = scene.renderer->renderStereo(T_w_b, rng, false);
      const StereoFeatures fa = extractor.extract(a.left, a.right);
      const StereoFeatures fb = extractor.detectLeft(b.left);
      std::vector<Vec3> p_w;
      std::vector<ImageObservation> obs;
      const SE3 T_b_w = T_w_b.inverse();
      for (std::size_t i = 0; i < fa.keypoints.size(); ++i) {
        if (fa.depth[i] <= 0) continue;
        const cv::KeyPoint& k = fa.keypoints[i];
        double z = fa.depth[i];
        if (source != DepthSource::kStereo) {
          const int x = static_cast<int>(std::lround(k.pt.x)),
                    y = static_cast<int>(std::lround(k.pt.y));
          const double z_rendered = a.depth.z[static_cast<std::size_t>(y * a.depth.width + x)];
          if (z_rendered <= 0 || std::abs(z_rendered - fa.depth[i]) > 0.05 * z_rendered) continue;
          if (source == DepthSource::kRendered) z = z_rendered;
        }
        if (z > params.max_point_depth_m) continue;
        const Vec3 p_a((k.pt.x - scene.camera.cx()) * z / scene.camera.fx(),
                       (k.pt.y - scene.camera.cy()) * z / scene.camera.fy(), z);
        const Vec3 pw = T_w_a * p_a;
        const Vec3 pb = T_b_w * pw;
        if (pb.z() < 0.3) continue;
        const double u = scene.camera.fx() * pb.x() / pb.z() + scene.camera.cx(),
                     v = scene.camera.fy() * pb.y() / pb.z() + scene.camera.cy();
        // the nearest descriptor among b's keypoints within 3 px (times the level scale)
        const Descriptor da = descriptorOf(fa, i);
        int best = 65, besti = -1;
        for (std::size_t j = 0; j < fb.keypoints.size(); ++j) {
          const cv::KeyPoint& kb = fb.keypoints[j];
          if (std::abs(kb.octave - k.octave) > 1) continue;
          if (std::hypot(kb.pt.x - u, kb.pt.y - v) > 3.0 * std::pow(1.2, kb.octave)) continue;
          const int h = hamming(da, descriptorOf(fb, j));
          if (h < best) best = h, besti = static_cast<int>(j);
        }
        if (besti < 0) continue;
        const cv::KeyPoint& kb = fb.keypoints[static_cast<std::size_t>(besti)];
        if (source == DepthSource::kRendered) {
          const int c = kb.octave - k.octave + 1;
          du[c] += kb.pt.x - u;
          dv[c] += kb.pt.y - v;
          ++dn[c];
          const int q = (v < scene.camera.cy() ? 0 : 2) + (u < scene.camera.cx() ? 0 : 1);
          qu[q] += kb.pt.x - u;
          qv[q] += kb.pt.y - v;
          ++qn[q];
        }
        const double sigma = params.pixel_sigma_px * std::pow(1.2, kb.octave);
        p_w.push_back(pw);
        obs.push_back(ImageObservation{Vec2(kb.pt.x, kb.pt.y), -1.0, 1.0 / (sigma * sigma)});
      }
      if (obs.size() < 30) continue;
      const SE3 start = T_b_w * makeSE3(Mat3::Identity(), Vec3(0.02, -0.01, 0.015));
      const PoseOnlyResult res = optimizePose(scene.camera, start, p_w, obs);
      const Vec3 e = res.T_c_w.inverse().translation() - T_w_b.translation();
      // in the body frame of b: x forward, y left, z up
      const Vec3 e_b =
          (T_w_b * sensors::defaultLeftCameraMount().inverse()).linear().transpose() * e;
      const Mat3 dR = (T_w_b.linear().transpose() * res.T_c_w.inverse().linear());  // camera frame
      rot_sum += logSO3(dR);
      sum += e_b;
      sum2 += e_b.cwiseProduct(e_b);
      ++n;
    }
    for (int c = 0; c < 3; ++c) {
      if (dn[c] > 0)
        std::printf("  level change %d: %d matches, mean u - u_true %.3f, v - v_true %.3f px\n",
                    c - 1, dn[c], du[c] / dn[c], dv[c] / dn[c]);
    }
    for (int q = 0; q < 4; ++q) {
      if (qn[q] > 0)
        std::printf("  %s %s: %d matches, mean u - u_true %.3f, v - v_true %.3f px\n",
                    q < 2 ? "top" : "bottom", q % 2 ? "right" : "left", qn[q], qu[q] / qn[q],
                    qv[q] / qn[q]);
    }
    const Vec3 mean = sum / n;
    const Vec3 sd = (sum2 / n - mean.cwiseProduct(mean)).cwiseSqrt();
    std::printf(
        "%s depth: %d views, step %.2f m, mean error forward %.2f left %.2f up %.2f mm (sd %.2f "
        "%.2f %.2f)\n",
        source == DepthSource::kStereo     ? "stereo"
        : source == DepthSource::kRendered ? "rendered"
                                           : "agreeing stereo",
        n, step, 1e3 * mean.x(), 1e3 * mean.y(), 1e3 * mean.z(), 1e3 * sd.x(), 1e3 * sd.y(),
        1e3 * sd.z());
    ASSERT_GT(n, 40);
    EXPECT_LT(std::abs(mean.z()),
              0.012);  // measured 8 mm (either depth); the forward and sideways errors are smaller
    EXPECT_LT(std::abs(mean.x()), source == DepthSource::kStereo
                                      ? 0.006
                                      : 0.004);  // forward: measured 3.4 / 0.05 / 0.15 mm short
    EXPECT_LT(std::abs(mean.y()), 0.008);
    std::printf(
        "  mean rotation error (camera axes x right, y down, z forward) %.4f %.4f %.4f deg\n",
        radToDeg(rot_sum.x() / n), radToDeg(rot_sum.y() / n), radToDeg(rot_sum.z() / n));
  }
}

}  // namespace
}  // namespace clb::estimation::orb
