#include "clbench/estimation/orb/tracking.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <utility>

#include "clbench/core/error.hpp"
#include "stage_timer.hpp"

namespace clb::estimation::orb {

Tracking::Tracking(Map& map, PointAligner& aligner, StageTimes& times, const OrbParams& params,
                   const sensors::CameraParams& camera, int budget, CandidateSelector selector,
                   bool lazy_stereo)
    : map_(map),
      aligner_(aligner),
      times_(times),
      params_(params),
      camera_(camera),
      extractor_(params.stereo, camera),
      budget_(budget),
      selector_(std::move(selector)),
      lazy_stereo_(lazy_stereo) {
  CLB_CHECK(budget_ <= 0 || selector_, "a matching budget needs a selector");
}

Frame Tracking::newFrame(const sensors::StereoCapture& images, const SE3& T_w_c_predicted,
                         const std::optional<HeadingReference>& heading) {
  Frame frame;
  {
    StageTimer timer(times_.detect_ms);
    frame = makeFrame(extractor_.detectLeft(images.left()), camera_);
  }
  frame.tilt = tiltPrior(T_w_c_predicted.inverse(), degToRad(params_.tilt_prior_sigma_deg));
  if (heading && params_.heading_prior_sigma_deg > 0.0) {
    frame.tilt.x_c = heading->R_w_c.row(0).transpose();  // the world's x axis in the camera frame
    frame.tilt.heading_sigma_rad =
        std::hypot(degToRad(params_.heading_prior_sigma_deg), heading->sigma_rad);
    frame.tilt.heading_fixed = true;
  }
  if (!lazy_stereo_ || map_.keyframes.empty())
    addStereo(frame, images);  // else after the pose is ready
  last_candidates_ = last_matched_ = last_temporary_matched_ = last_inliers_ = 0;
  return frame;
}

void Tracking::addStereo(Frame& frame, const sensors::StereoCapture& images) {
  if (frame.has_stereo) return;
  const sensors::Image8& right = images.right();  // a lazy right image renders here, untimed
  StageTimer timer(times_.stereo_ms);
  StereoFeatures f;
  f.keypoints = frame.keypoints;
  f.descriptors = cv::Mat(static_cast<int>(frame.descriptors.size()), 32, CV_8UC1);
  for (std::size_t i = 0; i < frame.descriptors.size(); ++i) {
    std::memcpy(f.descriptors.ptr<std::uint8_t>(static_cast<int>(i)), frame.descriptors[i].data(),
                32);
  }
  f.matching_left = std::move(frame.matching_left);  // released with f: a keyframe keeps no image
  extractor_.matchStereo(f, right);
  frame.right_x = f.right_x;
  frame.depth = f.depth;
  frame.has_stereo = true;
}

int Tracking::mappable(const Frame& frame) const {
  return static_cast<int>(std::count_if(frame.depth.begin(), frame.depth.end(), [&](float d) {
    return d > 0.0f && d < params_.max_point_depth_m;
  }));
}

bool Tracking::initialize(Frame& frame, std::int64_t index, const SE3& T_w_c_predicted,
                          TrackOutcome& out) {
  // the map starts from the first frame with enough stereo points, at the known pose
  if (mappable(frame) < params_.min_inliers * 2) return false;
  frame.T_c_w = T_w_c_predicted.inverse();
  out.state = TrackState::kTracked;
  out.T_w_c = T_w_c_predicted;
  out.offset_m = 0.0;
  last_tracked_frame_ = index;
  return true;
}

bool Tracking::track(Frame& frame, const sensors::StereoCapture& images, std::int64_t index,
                     const SE3& T_w_c_predicted, TrackOutcome& out) {
  const SE3 T_c_w_predicted = T_w_c_predicted.inverse();
  bool ok = false;
  {
    StageTimer timer(times_.track_ms);
    addTemporaryPoints();
    // the quality test: enough inliers, and near the IMU-propagated prediction (a pose
    // far from it fits a wrong set of matches)
    auto attempt = [&](double radius_px) {
      out.offset_m = -1.0;
      if (!trackLocalMap(frame, T_c_w_predicted, radius_px, index)) return false;
      out.offset_m = (frame.T_c_w.inverse().translation() - T_w_c_predicted.translation()).norm();
      return out.offset_m <= params_.max_prediction_offset_m;
    };
    ok = attempt(params_.search_radius_px) || attempt(params_.wide_search_radius_px);
  }
  if (!ok) {
    addStereo(frame, images);
    StageTimer timer(times_.reloc_ms);
    // a tracked pose refused only for its distance from the prediction, with the inliers
    // relocalization asks for and within its bound, is taken as one: after a loss it is
    // the dead-reckoned prediction that is off (and descriptor matching over the whole
    // image, below, rarely finds enough on these renders)
    ok = (params_.reloc_from_tracking && out.offset_m >= 0.0 &&
          frame.inliers >= params_.reloc_min_inliers &&
          out.offset_m <= relocalizationBoundM(index)) ||
         relocalize(frame, T_c_w_predicted, index);
    if (ok) out.state = TrackState::kRelocalized;
  } else {
    out.state = TrackState::kTracked;
  }
  dropTemporaryPoints(frame);
  if (!ok) {
    out.state = TrackState::kFailed;
    return false;
  }
  failures_ = 0;
  last_tracked_frame_ = index;
  out.T_w_c = frame.T_c_w.inverse();
  out.inliers = frame.inliers;
  out.offset_m = (out.T_w_c.translation() - T_w_c_predicted.translation()).norm();
  return true;
}

bool Tracking::newStartDue(Frame& frame, const sensors::StereoCapture& images,
                           const SE3& T_w_c_predicted) {
  // a new start: after `reinit_after_failures` failed frames in a row the frame's stereo
  // points become a keyframe at the predicted pose, so tracking resumes from there (the
  // old map stays, for map reuse and relocalization); the frame itself has no pose
  if (++failures_ < params_.reinit_after_failures) return false;
  addStereo(frame, images);
  if (mappable(frame) < params_.min_inliers * 2) return false;
  std::fill(frame.match.begin(), frame.match.end(), -1);
  frame.T_c_w = T_w_c_predicted.inverse();
  return true;
}

void Tracking::newStartMade(std::int64_t index) {
  failures_ = 0;
  last_tracked_frame_ = index;  // the new map starts where the prediction is
}

void Tracking::keepFrame(Frame& frame, const sensors::StereoCapture& images) {
  map_.last_points.clear();
  for (int p : frame.match) {
    if (p >= 0) map_.last_points.push_back(p);
  }
  // the next frame tracks this one's stereo points too, so stereo is needed on every
  // tracked frame; lazily, it runs here, after the pose is ready
  addStereo(frame, images);
}

void Tracking::finish(Frame& frame, TrackOutcome& out) {
  out.keypoints = static_cast<int>(frame.keypoints.size());
  out.stereo = frame.has_stereo
                   ? static_cast<int>(std::count_if(frame.depth.begin(), frame.depth.end(),
                                                    [](float d) { return d > 0.0f; }))
                   : 0;
  out.candidates = last_candidates_;
  out.matched = last_matched_;
  out.temporary_matched = last_temporary_matched_;
  if (out.state == TrackState::kFailed) out.inliers = last_inliers_;
}

void Tracking::addTemporaryPoints() {
  temp_begin_ = map_.points.size();
  if (params_.temporary_points == TemporaryPoints::kOff) return;
  for (const LastStereoPoint& l : last_stereo_) {
    MapPoint mp;
    mp.p_w = l.p_w;
    mp.descriptor = l.descriptor;
    mp.normal = l.normal;
    mp.max_distance = l.distance * std::pow(params_.stereo.scale_factor, l.octave);
    mp.min_distance =
        mp.max_distance / std::pow(params_.stereo.scale_factor, params_.stereo.levels - 1);
    mp.temporary = true;
    map_.points.push_back(mp);
  }
}

void Tracking::dropTemporaryPoints(Frame& frame) {
  const int first = static_cast<int>(temp_begin_);
  for (int& m : frame.match) {
    if (m >= first) m = -1;
  }
  std::erase_if(frame.duplicates, [&](const std::pair<int, int>& d) { return d.second >= first; });
  map_.points.resize(temp_begin_);
}

void Tracking::rememberLastFrame(const Frame& frame, bool keyframe) {
  // the stereo keypoints that are not map points (after a keyframe: those it did not map)
  last_stereo_.clear();
  const std::vector<int>& points = keyframe ? map_.keyframes.back().points : frame.match;
  const SE3 T_w_c = frame.T_c_w.inverse();
  for (std::size_t i = 0; i < frame.keypoints.size(); ++i) {
    if (points[i] >= 0 || frame.depth[i] <= 0.0f || frame.depth[i] > params_.max_point_depth_m)
      continue;
    const cv::KeyPoint& kp = frame.keypoints[i];
    const double z = frame.depth[i];
    const Vec3 p_c((kp.pt.x - camera_.cx()) * z / camera_.fx(),
                   (kp.pt.y - camera_.cy()) * z / camera_.fy(), z);
    const Vec3 p_w = T_w_c * p_c;
    const double dist = p_c.norm();
    last_stereo_.push_back(LastStereoPoint{p_w, frame.descriptors[i], dist, kp.octave,
                                           (p_w - T_w_c.translation()) / dist});
  }
}

void Tracking::moveWorld(const SE3& T_new_old) {
  for (LastStereoPoint& l : last_stereo_) {
    l.p_w = T_new_old * l.p_w;
    l.normal = T_new_old.linear() * l.normal;
  }
}

std::vector<int> Tracking::localKeyframes(const SE3& T_w_c_predicted) const {
  // keyframes that see the last frame's points, most shared first
  std::map<int, int> shared;
  for (int p : map_.last_points) {
    if (map_.points[static_cast<std::size_t>(p)].bad) continue;
    for (const auto& [kf, kp] : map_.points[static_cast<std::size_t>(p)].observations) ++shared[kf];
  }
  std::vector<std::pair<int, int>> ranked(shared.begin(), shared.end());
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<int> out;
  auto add = [&](int kf) {
    if (std::find(out.begin(), out.end(), kf) == out.end()) out.push_back(kf);
  };
  add(static_cast<int>(map_.keyframes.size()) - 1);
  for (const auto& [kf, n] : ranked) {
    if (static_cast<int>(out.size()) >= params_.local_keyframes) break;
    add(kf);
  }
  // map reuse: keyframes near the predicted pose looking the same way, wherever they are in time
  const Vec3 c = T_w_c_predicted.translation();
  const Vec3 axis = T_w_c_predicted.linear().col(2);
  const double min_cos = std::cos(degToRad(params_.reuse_max_angle_deg));
  std::vector<std::pair<double, int>> near;
  for (int k = 0; k < static_cast<int>(map_.keyframes.size()); ++k) {
    const KeyFrame& kf = map_.keyframes[static_cast<std::size_t>(k)];
    const double d = (kf.center() - c).norm();
    if (kf.map == map_.current && d < params_.reuse_radius_m && kf.axis().dot(axis) > min_cos)
      near.emplace_back(d, k);
  }
  std::sort(near.begin(), near.end());
  int reused = 0;
  for (const auto& [d, k] : near) {
    if (reused >= params_.reuse_keyframes) break;
    if (std::find(out.begin(), out.end(), k) == out.end()) {
      out.push_back(k);
      ++reused;
    }
  }
  return out;
}

bool Tracking::trackLocalMap(Frame& frame, const SE3& T_c_w_predicted, double radius_px,
                             std::int64_t stamp) {
  const double log_scale = std::log(params_.stereo.scale_factor);
  const int levels = params_.stereo.levels;
  const SE3 T_w_c = T_c_w_predicted.inverse();
  const Vec3 center = T_w_c.translation();
  // candidates: local map points that project into the image at a plausible scale and angle
  std::vector<Candidate> candidates;
  const std::int64_t call = ++local_calls_;
  std::vector<int> searched;  // the local keyframes' points, then the temporary ones
  for (int k : localKeyframes(T_w_c)) {
    for (int p : map_.keyframes[static_cast<std::size_t>(k)].points) {
      if (p >= 0) searched.push_back(p);
    }
  }
  for (std::size_t p = temp_begin_; p < map_.points.size(); ++p)
    searched.push_back(static_cast<int>(p));
  {
    for (int p : searched) {
      MapPoint& mp = map_.points[static_cast<std::size_t>(p)];
      if (mp.bad || mp.local_stamp == call) continue;
      mp.local_stamp = call;
      const Vec3 p_c = T_c_w_predicted * mp.p_w;
      if (p_c.z() < 0.05) continue;
      const Vec2 uv(camera_.fx() * p_c.x() / p_c.z() + camera_.cx(),
                    camera_.fy() * p_c.y() / p_c.z() + camera_.cy());
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > camera_.width - 1 || uv.y() > camera_.height - 1)
        continue;
      const Vec3 ray = mp.p_w - center;
      const double dist = ray.norm();
      if (dist < 0.8 * mp.min_distance || dist > 1.2 * mp.max_distance) continue;
      if (ray.dot(mp.normal) < params_.min_view_cos * dist) continue;
      const int level = std::clamp(
          static_cast<int>(std::ceil(std::log(mp.max_distance / dist) / log_scale)), 0, levels - 1);
      candidates.push_back(Candidate{p, p_c, uv, level});
    }
  }
  // matching order: all candidates, or the most informative ones under the budget
  std::vector<int> order;
  if (budget_ > 0) {
    order = selector_(candidates, std::min(budget_, static_cast<int>(candidates.size())));
    // after the selected ones, the rest in their order: used only while the budget is not met
    std::vector<bool> chosen(candidates.size(), false);
    for (int i : order) chosen[static_cast<std::size_t>(i)] = true;
    for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
      if (!chosen[static_cast<std::size_t>(i)]) order.push_back(i);
    }
  } else {
    order.resize(candidates.size());
    for (int i = 0; i < static_cast<int>(order.size()); ++i) order[static_cast<std::size_t>(i)] = i;
  }
  if (params_.temporary_points == TemporaryPoints::kFallback) {
    std::stable_partition(order.begin(), order.end(), [&](int i) {
      return !map_.points[static_cast<std::size_t>(candidates[static_cast<std::size_t>(i)].point)]
                  .temporary;
    });
  }
  std::fill(frame.match.begin(), frame.match.end(), -1);
  frame.duplicates.clear();
  std::vector<int> match_dist(frame.keypoints.size(), std::numeric_limits<int>::max());
  int matched = 0;
  for (int ci : order) {
    if (budget_ > 0 && matched >= budget_) break;
    const Candidate& c = candidates[static_cast<std::size_t>(ci)];
    MapPoint& mp = map_.points[static_cast<std::size_t>(c.point)];
    if (mp.visible_stamp != stamp) {  // searched in this frame: counts for the found ratio
      mp.visible_stamp = stamp;
      ++mp.visible;
    }
    const double r = radius_px * std::pow(params_.stereo.scale_factor, c.level);
    const int x0 = std::max(0, static_cast<int>((c.uv.x() - r) / kCellPx)),
              x1 = std::min(frame.grid_cols - 1, static_cast<int>((c.uv.x() + r) / kCellPx));
    const int y0 = std::max(0, static_cast<int>((c.uv.y() - r) / kCellPx)),
              y1 = std::min(frame.grid_rows - 1, static_cast<int>((c.uv.y() + r) / kCellPx));
    int best = 256, second = 256, best_i = -1, best_level = -1, second_level = -1;
    for (int gy = y0; gy <= y1; ++gy) {
      for (int gx = x0; gx <= x1; ++gx) {
        for (int i : frame.grid[static_cast<std::size_t>(gy * frame.grid_cols + gx)]) {
          const cv::KeyPoint& kp = frame.keypoints[static_cast<std::size_t>(i)];
          if (kp.octave < c.level - 1 || kp.octave > c.level + 1) continue;
          const double dx = kp.pt.x - c.uv.x(), dy = kp.pt.y - c.uv.y();
          if (dx * dx + dy * dy > r * r) continue;
          const int d = hamming(mp.descriptor, frame.descriptors[static_cast<std::size_t>(i)]);
          if (d < best) {
            second = best;
            second_level = best_level;
            best = d;
            best_i = i;
            best_level = kp.octave;
          } else if (d < second) {
            second = d;
            second_level = kp.octave;
          }
        }
      }
    }
    if (best_i < 0 || best > params_.max_descriptor_distance) continue;
    if (best_level == second_level && best > params_.match_ratio * second) continue;
    const std::size_t bi = static_cast<std::size_t>(best_i);
    // a keypoint goes to a map point before a temporary one, then to the closer descriptor
    const int held = frame.match[bi];
    const bool temp = mp.temporary,
               held_temp = held >= 0 && map_.points[static_cast<std::size_t>(held)].temporary;
    if (held >= 0 && (temp && !held_temp)) continue;
    if (held >= 0 && temp == held_temp &&
        match_dist[bi] <= best) {  // maybe the same landmark twice
      frame.duplicates.emplace_back(best_i, c.point);
      continue;
    }
    if (held < 0) {
      ++matched;
    } else {
      frame.duplicates.emplace_back(best_i, held);
    }
    frame.match[bi] = c.point;
    match_dist[bi] = best;
  }
  last_candidates_ = static_cast<int>(candidates.size());
  last_matched_ = matched;
  last_temporary_matched_ =
      static_cast<int>(std::count_if(frame.match.begin(), frame.match.end(), [&](int m) {
        return m >= 0 && map_.points[static_cast<std::size_t>(m)].temporary;
      }));
  // pose-only optimization on the matches
  std::vector<Vec3> p_w;
  std::vector<ImageObservation> obs;
  std::vector<std::size_t> kp_of;
  for (std::size_t i = 0; i < frame.match.size(); ++i) {
    if (frame.match[i] < 0) continue;
    const cv::KeyPoint& kp = frame.keypoints[i];
    p_w.push_back(map_.points[static_cast<std::size_t>(frame.match[i])].p_w);
    obs.push_back(
        map_.observation(kp, frame.has_stereo ? static_cast<double>(frame.right_x[i]) : -1.0));
    kp_of.push_back(i);
  }
  if (static_cast<int>(obs.size()) < params_.min_inliers) return false;
  PoseOnlyOptions options;
  options.tilt = frame.tilt;
  const PoseOnlyResult res = optimizePose(camera_, T_c_w_predicted, p_w, obs, options);
  last_inliers_ = res.inliers;
  if (res.inliers < params_.min_inliers) return false;
  frame.T_c_w = res.T_c_w;
  frame.inliers = res.inliers;
  frame.map_inliers = 0;
  for (std::size_t j = 0; j < kp_of.size(); ++j) {
    if (res.inlier[j]) {
      MapPoint& mp = map_.points[static_cast<std::size_t>(frame.match[kp_of[j]])];
      ++mp.found;
      if (!mp.temporary) ++frame.map_inliers;
    } else {
      frame.match[kp_of[j]] = -1;
    }
  }
  return true;
}

double Tracking::relocalizationBoundM(std::int64_t stamp) const {
  const double lost_s = last_tracked_frame_ < 0
                            ? 0.0
                            : static_cast<double>(stamp - last_tracked_frame_) / camera_.rate_hz;
  return params_.reloc_max_jump_m + params_.reloc_jump_growth_mps * lost_s;
}

bool Tracking::relocalize(Frame& frame, const SE3& T_c_w_predicted, std::int64_t stamp) {
  // candidate keyframes: nearest the predicted pose first
  const Vec3 c = T_c_w_predicted.inverse().translation();
  std::vector<std::pair<double, int>> ranked;
  for (int k = 0; k < static_cast<int>(map_.keyframes.size()); ++k) {
    if (map_.keyframes[static_cast<std::size_t>(k)].map == map_.current)
      ranked.emplace_back((map_.keyframes[static_cast<std::size_t>(k)].center() - c).norm(), k);
  }
  std::sort(ranked.begin(), ranked.end());
  if (static_cast<int>(ranked.size()) > params_.reloc_keyframes)
    ranked.resize(static_cast<std::size_t>(params_.reloc_keyframes));
  const double max_jump_m = relocalizationBoundM(stamp);
  for (const auto& [d, k] : ranked) {
    const PointAlignment a =
        aligner_.alignToPoints(frame.keypoints, frame.descriptors, frame.depth, frame.right_x,
                               map_.keyframes[static_cast<std::size_t>(k)].points, frame.tilt,
                               T_c_w_predicted, params_.reloc_min_inliers / 2, 0.0);
    if (!a.ok) continue;
    // the IMU-propagated prediction bounds where the camera can be, the more loosely the
    // longer it has dead-reckoned
    if ((a.T_c_w.inverse().translation() - c).norm() > max_jump_m) continue;
    // confirm against the local map from the recovered pose
    if (trackLocalMap(frame, a.T_c_w, params_.search_radius_px, stamp) &&
        frame.inliers >= params_.reloc_min_inliers &&
        (frame.T_c_w.inverse().translation() - c).norm() <= max_jump_m) {
      return true;
    }
  }
  return false;
}

}  // namespace clb::estimation::orb
