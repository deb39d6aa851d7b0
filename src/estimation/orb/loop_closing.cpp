#include "clbench/estimation/orb/loop_closing.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "clbench/core/log.hpp"
#include "clbench/estimation/orb/pose_graph.hpp"

namespace clb::estimation::orb {

LoopClosing::LoopClosing(Map& map, LocalMapping& mapping, PointAligner& aligner, StageTimes& times,
                         const OrbParams& params)
    : map_(map), mapping_(mapping), aligner_(aligner), times_(times), params_(params) {}

std::optional<SE3> LoopClosing::closeLoop(int keyframe) {
  if (!params_.loop_closure || keyframe - last_loop_keyframe_ < params_.loop_cooldown_keyframes)
    return std::nullopt;
  const KeyFrame& cur = map_.keyframes[static_cast<std::size_t>(keyframe)];
  // candidates: old keyframes of this map near the new one, looking the same way, that
  // share no point with it (a place the map does not know it has seen again)
  std::vector<bool> linked(map_.keyframes.size(), false);
  linked[static_cast<std::size_t>(keyframe)] = true;
  for (const auto& [k, n] : map_.covisible(keyframe)) linked[static_cast<std::size_t>(k)] = true;
  // with map_merge, also the keyframes of older maps (any age: they never share a point)
  const double min_cos = std::cos(degToRad(params_.loop_max_angle_deg));
  std::vector<std::pair<double, int>> near;
  for (int k = 0; k < keyframe; ++k) {
    const KeyFrame& kf = map_.keyframes[static_cast<std::size_t>(k)];
    if (kf.map == cur.map) {
      if (linked[static_cast<std::size_t>(k)] || cur.frame - kf.frame < params_.loop_min_age_frames)
        continue;
    } else if (!params_.map_merge) {
      continue;
    }
    const double d = (kf.center() - cur.center()).norm();
    if (d < params_.loop_radius_m && kf.axis().dot(cur.axis()) > min_cos) near.emplace_back(d, k);
  }
  std::sort(near.begin(), near.end());
  if (static_cast<int>(near.size()) > params_.loop_candidates)
    near.resize(static_cast<std::size_t>(params_.loop_candidates));
  for (const auto& [d, k] : near) {
    // the candidate's place: its points and those of its most covisible old keyframes
    std::vector<int> place{k};
    for (const auto& [kk, n] : map_.covisible(k)) {
      if (place.size() >= 10) break;
      if (!linked[static_cast<std::size_t>(kk)] &&
          map_.keyframes[static_cast<std::size_t>(kk)].map ==
              map_.keyframes[static_cast<std::size_t>(k)].map)
        place.push_back(kk);
    }
    const std::vector<int> pts = map_.pointsOf(place);
    // with the keyframe's tilt and heading priors: the place's matches are few and weak
    // (a third right), and without the heading prior a wrong loop turned l2's map by
    // degrees; the gyro's heading drifts far less than such a match set can err
    PointAlignment a = aligner_.alignToPoints(
        cur.keypoints, cur.descriptors, cur.depth, cur.right_x, pts, cur.tilt, cur.T_c_w,
        params_.loop_min_inliers, params_.loop_search_radius_px);
    log::debug("loop: keyframe ", keyframe, " candidate ", k, " at ", d, " m: ", pts.size(),
               " points, ", a.point.size(), " matched, ", a.ransac_inliers, " RANSAC inliers, ",
               a.inliers, " pose inliers");
    if (!a.ok) continue;
    // matched again near the projections from the aligned pose: the wide search's few
    // right matches become many, and the alignment that of all of them
    const PointAlignment refined = aligner_.alignToPoints(
        cur.keypoints, cur.descriptors, cur.depth, cur.right_x, pts, cur.tilt, a.T_c_w,
        params_.loop_min_inliers, params_.wide_search_radius_px);
    log::debug("loop: refined: ", refined.point.size(), " matched, ", refined.inliers,
               " pose inliers");
    if (refined.ok && refined.inliers > a.inliers) a = refined;
    // the correction of the new keyframe: new T_w_c = T_new_old * old T_w_c
    const SE3 T_new_old = a.T_c_w.inverse() * cur.T_c_w;
    const double moved_m = (a.T_c_w.inverse().translation() - cur.center()).norm();
    const double turned = Eigen::AngleAxisd(T_new_old.linear()).angle();
    if (moved_m > params_.loop_max_correction_m ||
        turned > degToRad(params_.loop_max_correction_deg))
      continue;
    if (map_.keyframes[static_cast<std::size_t>(k)].map == cur.map) {
      correctLoop(keyframe, k, a);
      ++times_.loops;
    } else {
      mergeMaps(keyframe, k, T_new_old, a);
      ++times_.merges;
    }
    last_loop_keyframe_ = keyframe;
    return T_new_old;
  }
  return std::nullopt;
}

void LoopClosing::correctLoop(int keyframe, int candidate, const PointAlignment& matches) {
  // pose graph: the keyframes of this map from the candidate on are free, the candidate
  // and any older keyframe they are linked to fixed; edges are the current relative poses
  // (sequential, and to the most covisible keyframes) plus the loop's
  const int map = map_.keyframes[static_cast<std::size_t>(keyframe)].map;
  std::vector<int> node(map_.keyframes.size(), -1);
  PoseGraph graph;
  std::vector<int> ids;
  auto addNode = [&](int k, bool fixed) {
    if (node[static_cast<std::size_t>(k)] >= 0) return node[static_cast<std::size_t>(k)];
    node[static_cast<std::size_t>(k)] = static_cast<int>(ids.size());
    ids.push_back(k);
    graph.T_w_c.push_back(map_.keyframes[static_cast<std::size_t>(k)].T_c_w.inverse());
    graph.fixed.push_back(fixed);
    return node[static_cast<std::size_t>(k)];
  };
  auto addEdge = [&](int i, int j) {
    PoseGraphEdge e;
    e.i = i;
    e.j = j;
    e.T_i_j = graph.T_w_c[static_cast<std::size_t>(i)].inverse() *
              graph.T_w_c[static_cast<std::size_t>(j)];
    graph.edges.push_back(e);
  };
  for (int k = candidate; k <= keyframe; ++k) {
    if (map_.keyframes[static_cast<std::size_t>(k)].map == map) addNode(k, k == candidate);
  }
  int previous = -1;
  for (int k = candidate; k <= keyframe; ++k) {
    if (map_.keyframes[static_cast<std::size_t>(k)].map != map) continue;
    if (previous >= 0)
      addEdge(node[static_cast<std::size_t>(previous)], node[static_cast<std::size_t>(k)]);
    previous = k;
    if (k == candidate) continue;
    int added = 0;
    for (const auto& [n, shared] : map_.covisible(k)) {
      if (added >= params_.loop_graph_neighbours) break;
      if (map_.keyframes[static_cast<std::size_t>(n)].map != map || n >= k || n == previous)
        continue;  // each pair once
      addEdge(addNode(n, n <= candidate), node[static_cast<std::size_t>(k)]);
      ++added;
    }
  }
  // the loop: where the candidate's points put the new keyframe
  PoseGraphEdge loop;
  loop.i = node[static_cast<std::size_t>(candidate)];
  loop.j = node[static_cast<std::size_t>(keyframe)];
  loop.T_i_j = graph.T_w_c[static_cast<std::size_t>(loop.i)].inverse() * matches.T_c_w.inverse();
  graph.edges.push_back(loop);
  const std::vector<SE3> before = graph.T_w_c;
  optimizePoseGraph(graph);
  // keyframes take their new poses, points move with the keyframe that made them
  std::vector<bool> moved(map_.keyframes.size(), false);
  for (std::size_t n = 0; n < ids.size(); ++n) {
    if (graph.fixed[n]) continue;
    KeyFrame& kf = map_.keyframes[static_cast<std::size_t>(ids[n])];
    kf.T_c_w = graph.T_w_c[n].inverse();
    kf.tilt = kf.tilt.inMovedWorld(graph.T_w_c[n].linear() * before[n].linear().transpose());
    moved[static_cast<std::size_t>(ids[n])] = true;
  }
  for (MapPoint& mp : map_.points) {
    if (mp.bad || mp.temporary || !moved[static_cast<std::size_t>(mp.first_keyframe)]) continue;
    const std::size_t n =
        static_cast<std::size_t>(node[static_cast<std::size_t>(mp.first_keyframe)]);
    mp.p_w = graph.T_w_c[n] * (before[n].inverse() * mp.p_w);
  }
  joinLoopMatches(keyframe, matches);
}

void LoopClosing::mergeMaps(int keyframe, int candidate, const SE3& T_new_old,
                            const PointAlignment& matches) {
  // the current map is one rigid body off the old one by the drift since the new start:
  // its keyframes and points move together, and it takes the old map's label
  const int from = map_.keyframes[static_cast<std::size_t>(keyframe)].map,
            to = map_.keyframes[static_cast<std::size_t>(candidate)].map;
  const SE3 T_old_new = T_new_old.inverse();
  for (MapPoint& mp : map_.points) {
    if (mp.bad || mp.temporary ||
        map_.keyframes[static_cast<std::size_t>(mp.first_keyframe)].map != from)
      continue;
    mp.p_w = T_new_old * mp.p_w;
    mp.normal = T_new_old.linear() * mp.normal;
  }
  for (KeyFrame& kf : map_.keyframes) {
    if (kf.map != from) continue;
    kf.T_c_w = kf.T_c_w * T_old_new;
    kf.tilt = kf.tilt.inMovedWorld(T_new_old.linear());
    kf.map = to;
  }
  map_.current = to;
  joinLoopMatches(keyframe, matches);
}

void LoopClosing::joinLoopMatches(int keyframe, const PointAlignment& matches) {
  // the loop's matches are one landmark each: the new keyframe's points join the old ones
  KeyFrame& cur = map_.keyframes[static_cast<std::size_t>(keyframe)];
  for (std::size_t m = 0; m < matches.point.size(); ++m) {
    if (!matches.inlier[m]) continue;
    const int old_point = matches.point[m], kp = matches.keypoint[m];
    if (map_.points[static_cast<std::size_t>(old_point)].bad) continue;
    const int mine = cur.points[static_cast<std::size_t>(kp)];
    if (mine == old_point) continue;
    const auto& obs = map_.points[static_cast<std::size_t>(old_point)].observations;
    if (std::any_of(obs.begin(), obs.end(), [&](const auto& o) { return o.first == keyframe; }))
      continue;
    if (mine >= 0) {
      map_.replacePoint(mine, old_point);
    } else {
      cur.points[static_cast<std::size_t>(kp)] = old_point;
      map_.points[static_cast<std::size_t>(old_point)].observations.emplace_back(keyframe, kp);
      std::sort(map_.points[static_cast<std::size_t>(old_point)].observations.begin(),
                map_.points[static_cast<std::size_t>(old_point)].observations.end());
    }
  }
  mapping_.localBundleAdjustment(keyframe);
  map_.last_points.clear();
  for (int p : cur.points) {
    if (p >= 0 && !map_.points[static_cast<std::size_t>(p)].bad) map_.last_points.push_back(p);
  }
}

}  // namespace clb::estimation::orb
