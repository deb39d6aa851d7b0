#include "clbench/estimation/orb/local_mapping.hpp"

#include <algorithm>
#include <map>
#include <utility>

#include "stage_timer.hpp"

namespace clb::estimation::orb {

LocalMapping::LocalMapping(Map& map, StageTimes& times, const OrbParams& params,
                           const sensors::CameraParams& camera, int budget)
    : map_(map), times_(times), params_(params), camera_(camera), budget_(budget) {}

void LocalMapping::frameTracked(Frame& frame, bool fuse) {
  if (fuse) {
    StageTimer timer(times_.mapping_ms);
    fuseDuplicates(frame);
  }
  frame.duplicates.clear();
  ++frames_since_keyframe_;
}

void LocalMapping::fuseDuplicates(Frame& frame) {
  // a point that matched the same keypoint as an inlier and agrees with it is the same
  // landmark mapped twice: the one with fewer observations joins the other
  for (const auto& [kp, other] : frame.duplicates) {
    const int winner = frame.match[static_cast<std::size_t>(kp)];
    if (winner < 0 || winner == other || map_.points[static_cast<std::size_t>(other)].bad ||
        map_.points[static_cast<std::size_t>(winner)].bad) {
      continue;
    }
    const cv::KeyPoint& key = frame.keypoints[static_cast<std::size_t>(kp)];
    const ImageObservation obs = map_.observation(key, -1.0);
    if (reprojectionChi2(camera_, frame.T_c_w, map_.points[static_cast<std::size_t>(other)].p_w,
                         obs) > kChi2Mono)
      continue;
    const bool keep_winner = map_.points[static_cast<std::size_t>(winner)].observations.size() >=
                             map_.points[static_cast<std::size_t>(other)].observations.size();
    const int keep = keep_winner ? winner : other, drop = keep_winner ? other : winner;
    map_.replacePoint(drop, keep);
    frame.match[static_cast<std::size_t>(kp)] = keep;
  }
  frame.duplicates.clear();
}

bool LocalMapping::needKeyframe(const Frame& frame) const {
  if (frames_since_keyframe_ >= params_.keyframe_max_frames) return true;
  if (frames_since_keyframe_ < params_.keyframe_min_frames) return false;
  // the newest keyframe's points that other keyframes confirm
  int reference = 0;
  for (int p : map_.keyframes.back().points) {
    if (p >= 0 && map_.points[static_cast<std::size_t>(p)].observations.size() >= 2) ++reference;
  }
  // under a matching budget no frame matches more than the budget, so both thresholds
  // are taken of what the budget can reach (without the cap every gf frame falls short
  // and every keyframe_min_frames-th frame becomes a keyframe)
  int min_inliers = params_.keyframe_min_inliers;
  if (budget_ > 0) {
    reference = std::min(reference, budget_);
    min_inliers = std::min(min_inliers, budget_ / 2);
  }
  return frame.map_inliers < min_inliers ||
         frame.map_inliers < params_.keyframe_track_ratio * reference;
}

void LocalMapping::insertKeyframe(const Frame& frame, std::int64_t index, bool adjust) {
  ++times_.keyframes;
  const int id = static_cast<int>(map_.keyframes.size());
  KeyFrame kf;
  kf.frame = index;
  kf.map = map_.current;
  kf.T_c_w = frame.T_c_w;
  kf.tilt = frame.tilt;
  kf.keypoints = frame.keypoints;
  kf.descriptors = frame.descriptors;
  kf.right_x = frame.right_x;
  kf.depth = frame.depth;
  kf.points = frame.match;
  map_.keyframes.push_back(std::move(kf));
  const KeyFrame& k = map_.keyframes.back();
  for (std::size_t i = 0; i < k.points.size(); ++i) {
    const int p = k.points[i];
    if (p < 0) continue;
    MapPoint& mp = map_.points[static_cast<std::size_t>(p)];
    mp.observations.emplace_back(id, static_cast<int>(i));
    map_.updatePointDescriptor(mp);
    Vec3 n = Vec3::Zero();
    for (const auto& [kfi, kpi] : mp.observations)
      n += (mp.p_w - map_.keyframes[static_cast<std::size_t>(kfi)].center()).normalized();
    mp.normal = n.normalized();
  }
  // new points from the stereo matches not yet in the map; one per image location (ORB
  // finds a corner again on neighbouring pyramid levels)
  std::vector<std::size_t> taken;
  for (std::size_t i = 0; i < k.points.size(); ++i) {
    if (k.points[i] >= 0) taken.push_back(i);
  }
  const double min_gap2 = params_.min_point_gap_px * params_.min_point_gap_px;
  auto near_taken = [&](std::size_t i) {
    const cv::Point2f& a = k.keypoints[i].pt;
    return std::any_of(taken.begin(), taken.end(), [&](std::size_t j) {
      const cv::Point2f& b = k.keypoints[j].pt;
      return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) < min_gap2;
    });
  };
  for (int i = 0; i < static_cast<int>(k.points.size()); ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    if (k.points[si] >= 0 || k.depth[si] <= 0.0f || k.depth[si] > params_.max_point_depth_m ||
        near_taken(si))
      continue;
    const int p = map_.createPoint(k, id, i);
    map_.keyframes.back().points[si] = p;
    recent_points_.push_back(p);
    taken.push_back(si);
  }
  frames_since_keyframe_ = 0;
  map_.last_points.clear();
  for (int p : map_.keyframes.back().points) {
    if (p >= 0) map_.last_points.push_back(p);
  }
  cullRecentPoints();
  if (id > 0 && adjust) localBundleAdjustment(id);
}

void LocalMapping::cullRecentPoints() {
  const int current = static_cast<int>(map_.keyframes.size()) - 1;
  std::vector<int> keep;
  for (int p : recent_points_) {
    MapPoint& mp = map_.points[static_cast<std::size_t>(p)];
    if (mp.bad) continue;
    const int age = current - mp.first_keyframe;
    if (static_cast<double>(mp.found) < params_.min_found_ratio * mp.visible ||
        (age >= params_.cull_after_keyframes && mp.observations.size() < 2)) {
      map_.markBad(p);
    } else if (age < params_.cull_after_keyframes) {
      keep.push_back(p);
    }
  }
  recent_points_ = std::move(keep);
}

void LocalMapping::localBundleAdjustment(int keyframe) {
  std::vector<int> window{keyframe};
  for (const auto& [kf, n] : map_.covisible(keyframe)) {
    if (static_cast<int>(window.size()) >= params_.ba_window) break;
    window.push_back(kf);
  }
  const std::vector<int> point_ids = map_.pointsOf(window);
  // fixed keyframes: the others that see these points, most shared first
  std::map<int, int> shared;
  for (int p : point_ids) {
    for (const auto& [kf, kp] : map_.points[static_cast<std::size_t>(p)].observations) {
      if (std::find(window.begin(), window.end(), kf) == window.end()) ++shared[kf];
    }
  }
  std::vector<std::pair<int, int>> ranked(shared.begin(), shared.end());
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<int> poses = window;
  std::vector<bool> fixed(window.size(), false);
  for (std::size_t i = 0; i < window.size(); ++i)
    fixed[i] = window[i] == 0;  // the first keyframe holds the gauge
  for (const auto& [kf, n] : ranked) {
    if (static_cast<int>(poses.size() - window.size()) >= params_.ba_max_fixed) break;
    poses.push_back(kf);
    fixed.push_back(true);
  }
  if (std::find(fixed.begin(), fixed.end(), true) == fixed.end()) {
    // no keyframe outside the window: hold the oldest one
    const auto oldest = std::min_element(window.begin(), window.end()) - window.begin();
    fixed[static_cast<std::size_t>(oldest)] = true;
  }
  std::map<int, int> pose_index;
  BundleProblem bp;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    pose_index[poses[i]] = static_cast<int>(i);
    bp.T_c_w.push_back(map_.keyframes[static_cast<std::size_t>(poses[i])].T_c_w);
    bp.tilt.push_back(map_.keyframes[static_cast<std::size_t>(poses[i])].tilt);
  }
  bp.fixed = fixed;
  std::vector<std::pair<int, int>> edge_obs;  // (keyframe, keypoint) of each edge
  for (std::size_t j = 0; j < point_ids.size(); ++j) {
    const MapPoint& mp = map_.points[static_cast<std::size_t>(point_ids[j])];
    bp.p_w.push_back(mp.p_w);
    for (const auto& [kf, kp] : mp.observations) {
      const auto it = pose_index.find(kf);
      if (it == pose_index.end()) continue;
      const KeyFrame& k = map_.keyframes[static_cast<std::size_t>(kf)];
      const cv::KeyPoint& key = k.keypoints[static_cast<std::size_t>(kp)];
      bp.edges.push_back({it->second, static_cast<int>(j),
                          map_.observation(key, k.right_x[static_cast<std::size_t>(kp)])});
      edge_obs.emplace_back(kf, kp);
    }
  }
  const std::vector<bool> outlier = bundleAdjust(camera_, bp, BundleOptions{params_.ba_iterations});
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!fixed[i]) map_.keyframes[static_cast<std::size_t>(poses[i])].T_c_w = bp.T_c_w[i];
  }
  for (std::size_t j = 0; j < point_ids.size(); ++j)
    map_.points[static_cast<std::size_t>(point_ids[j])].p_w = bp.p_w[j];
  // outlier observations leave the map; a point with none left is bad
  for (std::size_t e = 0; e < bp.edges.size(); ++e) {
    if (!outlier[e]) continue;
    const int p = point_ids[static_cast<std::size_t>(bp.edges[e].point)];
    MapPoint& mp = map_.points[static_cast<std::size_t>(p)];
    const auto [kf, kp] = edge_obs[e];
    map_.keyframes[static_cast<std::size_t>(kf)].points[static_cast<std::size_t>(kp)] = -1;
    mp.observations.erase(
        std::remove(mp.observations.begin(), mp.observations.end(), std::make_pair(kf, kp)),
        mp.observations.end());
    if (mp.observations.empty()) mp.bad = true;
  }
}

}  // namespace clb::estimation::orb
