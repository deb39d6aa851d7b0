#include "clbench/estimation/orb/point_alignment.hpp"

#include <algorithm>
#include <cstddef>

#include <Eigen/Geometry>

namespace clb::estimation::orb {

PointAligner::PointAligner(const Map& map, const OrbParams& params,
                           const sensors::CameraParams& camera, Rng rng)
    : map_(map), params_(params), camera_(camera), rng_(rng) {}

PointAlignment PointAligner::alignToPoints(const std::vector<cv::KeyPoint>& keypoints,
                                           const std::vector<Descriptor>& descriptors,
                                           const std::vector<float>& depth,
                                           const std::vector<float>& right_x,
                                           const std::vector<int>& points, const TiltPrior& tilt,
                                           const SE3& T_c_w0, int min_inliers, double radius_px) {
  // descriptor matches of the map points to stereo keypoints (within radius_px of where
  // T_c_w0 projects them, if radius_px > 0)
  PointAlignment a;
  const int max_distance =
      radius_px > 0.0 ? params_.max_descriptor_distance : params_.reloc_max_descriptor_distance;
  const double ratio = radius_px > 0.0 ? params_.match_ratio : 0.75;
  for (int p : points) {
    if (p < 0 || map_.points[static_cast<std::size_t>(p)].bad) continue;
    const Descriptor& desc = map_.points[static_cast<std::size_t>(p)].descriptor;
    Vec2 uv = Vec2::Zero();
    if (radius_px > 0.0) {
      const Vec3 p_c = T_c_w0 * map_.points[static_cast<std::size_t>(p)].p_w;
      if (p_c.z() < 0.1) continue;
      uv = Vec2(camera_.fx() * p_c.x() / p_c.z() + camera_.cx(),
                camera_.fy() * p_c.y() / p_c.z() + camera_.cy());
    }
    int best = 256, second = 256, best_i = -1;
    for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
      if (depth[static_cast<std::size_t>(i)] <= 0.0f) continue;
      if (radius_px > 0.0) {
        const double dx = keypoints[static_cast<std::size_t>(i)].pt.x - uv.x(),
                     dy = keypoints[static_cast<std::size_t>(i)].pt.y - uv.y();
        if (dx * dx + dy * dy > radius_px * radius_px) continue;
      }
      int dist = hamming(desc, descriptors[static_cast<std::size_t>(i)]);
      if (radius_px > 0.0) {  // a place seen again from elsewhere: the nearest of the point's views
        for (const auto& [kf, kp] : map_.points[static_cast<std::size_t>(p)].observations) {
          dist = std::min(dist, hamming(map_.keyframes[static_cast<std::size_t>(kf)]
                                            .descriptors[static_cast<std::size_t>(kp)],
                                        descriptors[static_cast<std::size_t>(i)]));
        }
      }
      if (dist < best) {
        second = best;
        best = dist;
        best_i = i;
      } else if (dist < second) {
        second = dist;
      }
    }
    if (best_i >= 0 && best <= max_distance && best <= ratio * second) {
      a.point.push_back(p);
      a.keypoint.push_back(best_i);
    }
  }
  const int n = static_cast<int>(a.point.size());
  if (n < min_inliers) return a;
  std::vector<Vec3> q_c(static_cast<std::size_t>(n)), p_w(static_cast<std::size_t>(n));
  std::vector<ImageObservation> obs(static_cast<std::size_t>(n));
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
    const std::size_t i = static_cast<std::size_t>(a.keypoint[j]);
    const cv::KeyPoint& kp = keypoints[i];
    const double z = depth[i];
    q_c[j] = Vec3((kp.pt.x - camera_.cx()) * z / camera_.fx(),
                  (kp.pt.y - camera_.cy()) * z / camera_.fy(), z);
    p_w[j] = map_.points[static_cast<std::size_t>(a.point[j])].p_w;
    obs[j] = map_.observation(kp, right_x[i]);
  }
  // RANSAC over 3-point rigid alignments (the stereo points to the map's)
  SE3 best_T = T_c_w0;
  int best_inliers = 0;
  for (int it = 0; it < params_.reloc_iterations; ++it) {
    int s[3];
    for (int& si : s) si = static_cast<int>(rng_.uniform() * n) % n;
    if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) continue;
    Eigen::Matrix3d src, dst;
    for (int m = 0; m < 3; ++m) {
      src.col(m) = p_w[static_cast<std::size_t>(s[m])];
      dst.col(m) = q_c[static_cast<std::size_t>(s[m])];
    }
    SE3 T;
    T.matrix() = Eigen::umeyama(src, dst, false);
    if (!T.matrix().allFinite()) continue;
    int inl = 0;
    for (int j = 0; j < n; ++j) {
      if (reprojectionChi2(camera_, T, p_w[static_cast<std::size_t>(j)],
                           obs[static_cast<std::size_t>(j)]) < kChi2Stereo)
        ++inl;
    }
    if (inl > best_inliers) {
      best_inliers = inl;
      best_T = T;
    }
  }
  a.ransac_inliers = best_inliers;
  if (best_inliers < min_inliers) return a;
  PoseOnlyOptions options;
  options.tilt = tilt;
  const PoseOnlyResult res = optimizePose(camera_, best_T, p_w, obs, options);
  a.T_c_w = res.T_c_w;
  a.inlier = res.inlier;
  a.inliers = res.inliers;
  a.ok = res.inliers >= min_inliers;
  return a;
}

}  // namespace clb::estimation::orb
