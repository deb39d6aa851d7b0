#include "clbench/estimation/orb/map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>

namespace clb::estimation::orb {

int hamming(const Descriptor& a, const Descriptor& b) {
  return std::popcount(a[0] ^ b[0]) + std::popcount(a[1] ^ b[1]) + std::popcount(a[2] ^ b[2]) +
         std::popcount(a[3] ^ b[3]);
}

Map::Map(const OrbParams& params, const sensors::CameraParams& camera)
    : params_(params), camera_(camera) {}

std::vector<int> Map::pointsOf(const std::vector<int>& window) const {
  std::vector<int> out;
  std::vector<bool> taken(points.size(), false);
  for (int k : window) {
    for (int p : keyframes[static_cast<std::size_t>(k)].points) {
      if (p < 0 || taken[static_cast<std::size_t>(p)]) continue;
      taken[static_cast<std::size_t>(p)] = true;
      out.push_back(p);
    }
  }
  return out;
}

std::vector<std::pair<int, int>> Map::covisible(int keyframe) const {
  std::map<int, int> shared;
  for (int p : keyframes[static_cast<std::size_t>(keyframe)].points) {
    if (p < 0 || points[static_cast<std::size_t>(p)].bad) continue;
    for (const auto& [kf, kp] : points[static_cast<std::size_t>(p)].observations) {
      if (kf != keyframe) ++shared[kf];
    }
  }
  std::vector<std::pair<int, int>> out(shared.begin(), shared.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

void Map::updatePointDescriptor(MapPoint& p) const {
  // the observation descriptor with the least median distance to the others
  std::vector<Descriptor> ds;
  for (const auto& [kf, kp] : p.observations)
    ds.push_back(keyframes[static_cast<std::size_t>(kf)].descriptors[static_cast<std::size_t>(kp)]);
  if (ds.size() < 3) return;
  int best = std::numeric_limits<int>::max();
  for (std::size_t i = 0; i < ds.size(); ++i) {
    std::vector<int> d;
    for (std::size_t j = 0; j < ds.size(); ++j) d.push_back(hamming(ds[i], ds[j]));
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    if (d[d.size() / 2] < best) {
      best = d[d.size() / 2];
      p.descriptor = ds[i];
    }
  }
}

void Map::markBad(int point) {
  MapPoint& mp = points[static_cast<std::size_t>(point)];
  mp.bad = true;
  for (const auto& [kf, kp] : mp.observations)
    keyframes[static_cast<std::size_t>(kf)].points[static_cast<std::size_t>(kp)] = -1;
  mp.observations.clear();
}

void Map::replacePoint(int drop, int keep) {
  MapPoint& d = points[static_cast<std::size_t>(drop)];
  MapPoint& k = points[static_cast<std::size_t>(keep)];
  for (const auto& [kf, kp] : d.observations) {
    KeyFrame& key = keyframes[static_cast<std::size_t>(kf)];
    const bool seen = std::any_of(k.observations.begin(), k.observations.end(),
                                  [&](const auto& o) { return o.first == kf; });
    if (seen) {
      key.points[static_cast<std::size_t>(kp)] = -1;
    } else {
      key.points[static_cast<std::size_t>(kp)] = keep;
      k.observations.emplace_back(kf, kp);
    }
  }
  std::sort(k.observations.begin(), k.observations.end());
  k.visible += d.visible;
  k.found += d.found;
  d.observations.clear();
  d.bad = true;
  updatePointDescriptor(k);
}

int Map::createPoint(const KeyFrame& kf, int kf_id, int keypoint) {
  const std::size_t i = static_cast<std::size_t>(keypoint);
  const cv::KeyPoint& kp = kf.keypoints[i];
  const double z = kf.depth[i];
  const Vec3 p_c((kp.pt.x - camera_.cx()) * z / camera_.fx(),
                 (kp.pt.y - camera_.cy()) * z / camera_.fy(), z);
  MapPoint mp;
  const SE3 T_w_c = kf.T_c_w.inverse();
  mp.p_w = T_w_c * p_c;
  mp.descriptor = kf.descriptors[i];
  const Vec3 ray = mp.p_w - T_w_c.translation();
  const double dist = ray.norm();
  mp.normal = ray / dist;
  mp.max_distance = dist * std::pow(params_.stereo.scale_factor, kp.octave);
  mp.min_distance =
      mp.max_distance / std::pow(params_.stereo.scale_factor, params_.stereo.levels - 1);
  mp.observations.emplace_back(kf_id, keypoint);
  mp.first_keyframe = kf_id;
  points.push_back(mp);
  return static_cast<int>(points.size()) - 1;
}

ImageObservation Map::observation(const cv::KeyPoint& kp, double right_x) const {
  const double scale = std::pow(params_.stereo.scale_factor, kp.octave);
  const double sigma = params_.pixel_sigma_px * scale, sigma_d = params_.disparity_sigma_px * scale;
  return {Vec2(kp.pt.x, kp.pt.y), right_x, 1.0 / (sigma * sigma),
          sigma_d > 0.0 ? 1.0 / (sigma_d * sigma_d) : 0.0};
}

}  // namespace clb::estimation::orb
