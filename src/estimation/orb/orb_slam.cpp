#include "clbench/estimation/orb/orb_slam.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <utility>

#include <Eigen/Geometry>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/orb/pose_graph.hpp"

namespace clb::estimation::orb {

int hamming(const Descriptor& a, const Descriptor& b) {
  return std::popcount(a[0] ^ b[0]) + std::popcount(a[1] ^ b[1]) + std::popcount(a[2] ^ b[2]) +
         std::popcount(a[3] ^ b[3]);
}

double medianKeypointMotion(const std::vector<cv::KeyPoint>& a, const std::vector<Descriptor>& da,
                            const std::vector<cv::KeyPoint>& b, const std::vector<Descriptor>& db,
                            double radius_px) {
  std::vector<double> moved;
  const double r2 = radius_px * radius_px;
  for (std::size_t j = 0; j < b.size(); ++j) {
    int best = 51;
    double best_d2 = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].octave != b[j].octave) continue;
      const double dx = a[i].pt.x - b[j].pt.x, dy = a[i].pt.y - b[j].pt.y, d2 = dx * dx + dy * dy;
      if (d2 > r2) continue;
      const int h = hamming(da[i], db[j]);
      if (h < best) {
        best = h;
        best_d2 = d2;
      }
    }
    if (best <= 50) moved.push_back(std::sqrt(best_d2));
  }
  if (moved.size() < 10 || 2 * moved.size() < b.size())
    return std::numeric_limits<double>::infinity();
  std::nth_element(moved.begin(), moved.begin() + static_cast<std::ptrdiff_t>(moved.size() / 2),
                   moved.end());
  return moved[moved.size() / 2];
}

namespace {

constexpr int kCellPx = 16;  // keypoint grid of the projection search

/// Thread CPU time in ms (timing logs only; never affects results).
double cpuMs() { return static_cast<double>(threadCpuTimeNs()) * 1e-6; }

class StageTimer {
 public:
  explicit StageTimer(double& sink) : sink_(sink), start_(cpuMs()) {}
  ~StageTimer() { sink_ += cpuMs() - start_; }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& sink_;
  double start_;
};

Descriptor toDescriptor(const cv::Mat& m, int row) {
  Descriptor d{};
  std::memcpy(d.data(), m.ptr<std::uint8_t>(row), sizeof(Descriptor));
  return d;
}

}  // namespace

/// The frame being tracked: its features, a keypoint grid, and its matches.
struct OrbSlam::Frame {
  std::vector<cv::KeyPoint> keypoints;
  std::vector<Descriptor> descriptors;
  std::vector<float> right_x, depth;
  bool has_stereo = false;
  int grid_cols = 0, grid_rows = 0;
  std::vector<std::vector<int>> grid;
  std::vector<int> match;  ///< map point per keypoint, -1: none
  std::vector<std::pair<int, int>>
      duplicates;  ///< (keypoint, map point) that lost the keypoint to another point
  SE3 T_c_w = SE3::Identity();
  TiltPrior tilt;       ///< from the predicted pose
  int inliers = 0;      ///< pose-only inliers
  int map_inliers = 0;  ///< of them map points (not temporary)
};

OrbSlam::OrbSlam(const OrbParams& params, const sensors::CameraParams& camera, Rng rng, int budget,
                 CandidateSelector selector, bool lazy_stereo)
    : params_(params),
      camera_(camera),
      extractor_(params.stereo, camera),
      rng_(rng),
      budget_(budget),
      selector_(std::move(selector)),
      lazy_stereo_(lazy_stereo) {
  CLB_CHECK(budget_ <= 0 || selector_, "a matching budget needs a selector");
}

OrbSlam::Frame OrbSlam::makeFrame(const StereoFeatures& f) const {
  Frame fr;
  fr.keypoints = f.keypoints;
  fr.descriptors.reserve(f.keypoints.size());
  for (int i = 0; i < static_cast<int>(f.keypoints.size()); ++i)
    fr.descriptors.push_back(toDescriptor(f.descriptors, i));
  fr.right_x = f.right_x;
  fr.depth = f.depth;
  fr.grid_cols = (camera_.width + kCellPx - 1) / kCellPx;
  fr.grid_rows = (camera_.height + kCellPx - 1) / kCellPx;
  fr.grid.assign(static_cast<std::size_t>(fr.grid_cols * fr.grid_rows), {});
  for (int i = 0; i < static_cast<int>(fr.keypoints.size()); ++i) {
    const int cx =
        std::clamp(static_cast<int>(fr.keypoints[static_cast<std::size_t>(i)].pt.x) / kCellPx, 0,
                   fr.grid_cols - 1);
    const int cy =
        std::clamp(static_cast<int>(fr.keypoints[static_cast<std::size_t>(i)].pt.y) / kCellPx, 0,
                   fr.grid_rows - 1);
    fr.grid[static_cast<std::size_t>(cy * fr.grid_cols + cx)].push_back(i);
  }
  fr.match.assign(fr.keypoints.size(), -1);
  return fr;
}

void OrbSlam::addStereo(Frame& frame, const sensors::StereoImages& images) {
  if (frame.has_stereo) return;
  StageTimer timer(times_.stereo_ms);
  StereoFeatures f;
  f.keypoints = frame.keypoints;
  f.descriptors = cv::Mat(static_cast<int>(frame.descriptors.size()), 32, CV_8UC1);
  for (std::size_t i = 0; i < frame.descriptors.size(); ++i) {
    std::memcpy(f.descriptors.ptr<std::uint8_t>(static_cast<int>(i)), frame.descriptors[i].data(),
                32);
  }
  extractor_.matchStereo(f, images.left, images.right);
  frame.right_x = f.right_x;
  frame.depth = f.depth;
  frame.has_stereo = true;
}

TrackOutcome OrbSlam::process(const sensors::StereoImages& images, std::int64_t index,
                              const SE3& T_w_c_predicted,
                              const std::optional<HeadingReference>& heading,
                              const std::function<void()>& ready) {
  ++times_.frames;
  Frame frame;
  {
    StageTimer timer(times_.detect_ms);
    frame = makeFrame(extractor_.detectLeft(images.left));
  }
  frame.tilt = tiltPrior(T_w_c_predicted.inverse(), degToRad(params_.tilt_prior_sigma_deg));
  if (heading && params_.heading_prior_sigma_deg > 0.0) {
    frame.tilt.x_c = heading->R_w_c.row(0).transpose();  // the world's x axis in the camera frame
    frame.tilt.heading_sigma_rad =
        std::hypot(degToRad(params_.heading_prior_sigma_deg), heading->sigma_rad);
    frame.tilt.heading_fixed = true;
  }
  if (!lazy_stereo_ || keyframes_.empty())
    addStereo(frame, images);  // else after the pose is ready
  TrackOutcome out;
  last_candidates_ = last_matched_ = last_temporary_matched_ = last_inliers_ = 0;
  // on every way out: the per-frame counts and the rest test; the frame's keypoints then
  // join the recent frames of later rest tests (the frame is not used after this)
  auto finish = [&](TrackOutcome& o) {
    o.keypoints = static_cast<int>(frame.keypoints.size());
    o.stereo = frame.has_stereo
                   ? static_cast<int>(std::count_if(frame.depth.begin(), frame.depth.end(),
                                                    [](float d) { return d > 0.0f; }))
                   : 0;
    o.candidates = last_candidates_;
    o.matched = last_matched_;
    o.temporary_matched = last_temporary_matched_;
    if (o.state == TrackState::kFailed) {
      o.inliers = last_inliers_;
      // the rest test: a failed frame whose image stood still (a stopped robot) tells the
      // filter so, which keeps its dead reckoning from running away while the camera waits
      // against the frame rest_window_frames back, not the last one: between two frames
      // (3 cm at 1 m/s) a view of far walls moves less than the threshold
      o.at_rest = params_.rest_max_motion_px > 0.0 &&
                  static_cast<int>(recent_.size()) == params_.rest_window_frames &&
                  medianKeypointMotion(recent_.front().keypoints, recent_.front().descriptors,
                                       frame.keypoints, frame.descriptors,
                                       3.0) <= params_.rest_max_motion_px;
    }
    if (params_.rest_max_motion_px > 0.0) {
      if (static_cast<int>(recent_.size()) == params_.rest_window_frames) recent_.pop_front();
      recent_.push_back({std::move(frame.keypoints), std::move(frame.descriptors)});
    }
  };
  if (keyframes_.empty()) {
    // the map starts from the first frame with enough stereo points, at the known pose
    const int mappable =
        static_cast<int>(std::count_if(frame.depth.begin(), frame.depth.end(), [&](float d) {
          return d > 0.0f && d < params_.max_point_depth_m;
        }));
    if (mappable < params_.min_inliers * 2) {
      ready();
      finish(out);
      return out;
    }
    frame.T_c_w = T_w_c_predicted.inverse();
    out.state = TrackState::kTracked;
    out.T_w_c = T_w_c_predicted;
    out.offset_m = 0.0;
    last_tracked_frame_ = index;
    ready();
    StageTimer timer(times_.mapping_ms);
    insertKeyframe(frame, index);
    rememberLastFrame(frame, true);
    out.keyframe = true;
    finish(out);
    return out;
  }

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
    ready();
    // a new start: after `reinit_after_failures` failed frames in a row the frame's stereo
    // points become a keyframe at the predicted pose, so tracking resumes from there (the
    // old map stays, for map reuse and relocalization); the frame itself has no pose
    if (++failures_ >= params_.reinit_after_failures) {
      addStereo(frame, images);
      const int mappable =
          static_cast<int>(std::count_if(frame.depth.begin(), frame.depth.end(), [&](float d) {
            return d > 0.0f && d < params_.max_point_depth_m;
          }));
      if (mappable >= params_.min_inliers * 2) {
        StageTimer timer(times_.mapping_ms);
        std::fill(frame.match.begin(), frame.match.end(), -1);
        frame.T_c_w = T_c_w_predicted;
        ++map_;  // the old map and the new start disagree by the drift: never mix them
        insertKeyframe(frame, index, /*adjust=*/false);
        rememberLastFrame(frame, true);
        out.keyframe = true;
        failures_ = 0;
        last_tracked_frame_ = index;  // the new map starts where the prediction is
        ++times_.restarts;
      }
    }
    finish(out);
    return out;
  }
  failures_ = 0;
  last_tracked_frame_ = index;
  out.T_w_c = frame.T_c_w.inverse();
  out.inliers = frame.inliers;
  out.offset_m = (out.T_w_c.translation() - T_w_c_predicted.translation()).norm();
  ready();

  // map upkeep: not on the pose's path
  {
    StageTimer timer(times_.mapping_ms);
    fuseDuplicates(frame);
  }
  ++frames_since_keyframe_;
  last_points_.clear();
  for (int p : frame.match) {
    if (p >= 0) last_points_.push_back(p);
  }
  // the next frame tracks this one's stereo points too, so stereo is needed on every
  // tracked frame; lazily, it runs here, after the pose is ready
  addStereo(frame, images);
  if (needKeyframe(frame)) {
    StageTimer timer(times_.mapping_ms);
    insertKeyframe(frame, index);
    out.keyframe = true;
    if (const std::optional<SE3> correction = closeLoop(static_cast<int>(keyframes_.size()) - 1)) {
      out.world_correction = correction;
      frame.T_c_w = keyframes_.back().T_c_w;  // the last-frame points follow the corrected map
    }
  }
  {
    StageTimer timer(times_.mapping_ms);
    rememberLastFrame(frame, out.keyframe);
  }
  finish(out);
  return out;
}

void OrbSlam::addTemporaryPoints() {
  temp_begin_ = points_.size();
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
    points_.push_back(mp);
  }
}

void OrbSlam::dropTemporaryPoints(Frame& frame) {
  const int first = static_cast<int>(temp_begin_);
  for (int& m : frame.match) {
    if (m >= first) m = -1;
  }
  std::erase_if(frame.duplicates, [&](const std::pair<int, int>& d) { return d.second >= first; });
  points_.resize(temp_begin_);
}

void OrbSlam::rememberLastFrame(const Frame& frame, bool keyframe) {
  // the stereo keypoints that are not map points (after a keyframe: those it did not map)
  last_stereo_.clear();
  const std::vector<int>& points = keyframe ? keyframes_.back().points : frame.match;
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

std::vector<int> OrbSlam::pointsOf(const std::vector<int>& keyframes) const {
  std::vector<int> out;
  std::vector<bool> taken(points_.size(), false);
  for (int k : keyframes) {
    for (int p : keyframes_[static_cast<std::size_t>(k)].points) {
      if (p < 0 || taken[static_cast<std::size_t>(p)]) continue;
      taken[static_cast<std::size_t>(p)] = true;
      out.push_back(p);
    }
  }
  return out;
}

std::vector<std::pair<int, int>> OrbSlam::covisible(int keyframe) const {
  std::map<int, int> shared;
  for (int p : keyframes_[static_cast<std::size_t>(keyframe)].points) {
    if (p < 0 || points_[static_cast<std::size_t>(p)].bad) continue;
    for (const auto& [kf, kp] : points_[static_cast<std::size_t>(p)].observations) {
      if (kf != keyframe) ++shared[kf];
    }
  }
  std::vector<std::pair<int, int>> out(shared.begin(), shared.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

std::vector<int> OrbSlam::localKeyframes(const SE3& T_w_c_predicted) const {
  // keyframes that see the last frame's points, most shared first
  std::map<int, int> shared;
  for (int p : last_points_) {
    if (points_[static_cast<std::size_t>(p)].bad) continue;
    for (const auto& [kf, kp] : points_[static_cast<std::size_t>(p)].observations) ++shared[kf];
  }
  std::vector<std::pair<int, int>> ranked(shared.begin(), shared.end());
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<int> out;
  auto add = [&](int kf) {
    if (std::find(out.begin(), out.end(), kf) == out.end()) out.push_back(kf);
  };
  add(static_cast<int>(keyframes_.size()) - 1);
  for (const auto& [kf, n] : ranked) {
    if (static_cast<int>(out.size()) >= params_.local_keyframes) break;
    add(kf);
  }
  // map reuse: keyframes near the predicted pose looking the same way, wherever they are in time
  const Vec3 c = T_w_c_predicted.translation();
  const Vec3 axis = T_w_c_predicted.linear().col(2);
  const double min_cos = std::cos(degToRad(params_.reuse_max_angle_deg));
  std::vector<std::pair<double, int>> near;
  for (int k = 0; k < static_cast<int>(keyframes_.size()); ++k) {
    const KeyFrame& kf = keyframes_[static_cast<std::size_t>(k)];
    const double d = (kf.center() - c).norm();
    if (kf.map == map_ && d < params_.reuse_radius_m && kf.axis().dot(axis) > min_cos)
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

bool OrbSlam::trackLocalMap(Frame& frame, const SE3& T_c_w_predicted, double radius_px,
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
    for (int p : keyframes_[static_cast<std::size_t>(k)].points) {
      if (p >= 0) searched.push_back(p);
    }
  }
  for (std::size_t p = temp_begin_; p < points_.size(); ++p)
    searched.push_back(static_cast<int>(p));
  {
    for (int p : searched) {
      MapPoint& mp = points_[static_cast<std::size_t>(p)];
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
      return !points_[static_cast<std::size_t>(candidates[static_cast<std::size_t>(i)].point)]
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
    MapPoint& mp = points_[static_cast<std::size_t>(c.point)];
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
               held_temp = held >= 0 && points_[static_cast<std::size_t>(held)].temporary;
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
        return m >= 0 && points_[static_cast<std::size_t>(m)].temporary;
      }));
  // pose-only optimization on the matches
  std::vector<Vec3> p_w;
  std::vector<ImageObservation> obs;
  std::vector<std::size_t> kp_of;
  for (std::size_t i = 0; i < frame.match.size(); ++i) {
    if (frame.match[i] < 0) continue;
    const cv::KeyPoint& kp = frame.keypoints[i];
    p_w.push_back(points_[static_cast<std::size_t>(frame.match[i])].p_w);
    obs.push_back(observation(kp, frame.has_stereo ? static_cast<double>(frame.right_x[i]) : -1.0));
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
      MapPoint& mp = points_[static_cast<std::size_t>(frame.match[kp_of[j]])];
      ++mp.found;
      if (!mp.temporary) ++frame.map_inliers;
    } else {
      frame.match[kp_of[j]] = -1;
    }
  }
  return true;
}

double OrbSlam::relocalizationBoundM(std::int64_t stamp) const {
  const double lost_s = last_tracked_frame_ < 0
                            ? 0.0
                            : static_cast<double>(stamp - last_tracked_frame_) / camera_.rate_hz;
  return params_.reloc_max_jump_m + params_.reloc_jump_growth_mps * lost_s;
}

bool OrbSlam::relocalize(Frame& frame, const SE3& T_c_w_predicted, std::int64_t stamp) {
  // candidate keyframes: nearest the predicted pose first
  const Vec3 c = T_c_w_predicted.inverse().translation();
  std::vector<std::pair<double, int>> ranked;
  for (int k = 0; k < static_cast<int>(keyframes_.size()); ++k) {
    if (keyframes_[static_cast<std::size_t>(k)].map == map_)
      ranked.emplace_back((keyframes_[static_cast<std::size_t>(k)].center() - c).norm(), k);
  }
  std::sort(ranked.begin(), ranked.end());
  if (static_cast<int>(ranked.size()) > params_.reloc_keyframes)
    ranked.resize(static_cast<std::size_t>(params_.reloc_keyframes));
  const double max_jump_m = relocalizationBoundM(stamp);
  for (const auto& [d, k] : ranked) {
    const PointAlignment a =
        alignToPoints(frame.keypoints, frame.descriptors, frame.depth, frame.right_x,
                      keyframes_[static_cast<std::size_t>(k)].points, frame.tilt, T_c_w_predicted,
                      params_.reloc_min_inliers / 2, 0.0);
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

OrbSlam::PointAlignment OrbSlam::alignToPoints(const std::vector<cv::KeyPoint>& keypoints,
                                               const std::vector<Descriptor>& descriptors,
                                               const std::vector<float>& depth,
                                               const std::vector<float>& right_x,
                                               const std::vector<int>& points,
                                               const TiltPrior& tilt, const SE3& T_c_w0,
                                               int min_inliers, double radius_px) {
  // descriptor matches of the map points to stereo keypoints (within radius_px of where
  // T_c_w0 projects them, if radius_px > 0)
  PointAlignment a;
  const int max_distance =
      radius_px > 0.0 ? params_.max_descriptor_distance : params_.reloc_max_descriptor_distance;
  const double ratio = radius_px > 0.0 ? params_.match_ratio : 0.75;
  for (int p : points) {
    if (p < 0 || points_[static_cast<std::size_t>(p)].bad) continue;
    const Descriptor& desc = points_[static_cast<std::size_t>(p)].descriptor;
    Vec2 uv = Vec2::Zero();
    if (radius_px > 0.0) {
      const Vec3 p_c = T_c_w0 * points_[static_cast<std::size_t>(p)].p_w;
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
        for (const auto& [kf, kp] : points_[static_cast<std::size_t>(p)].observations) {
          dist = std::min(dist, hamming(keyframes_[static_cast<std::size_t>(kf)]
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
    p_w[j] = points_[static_cast<std::size_t>(a.point[j])].p_w;
    obs[j] = observation(kp, right_x[i]);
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

std::optional<SE3> OrbSlam::closeLoop(int keyframe) {
  if (!params_.loop_closure || keyframe - last_loop_keyframe_ < params_.loop_cooldown_keyframes)
    return std::nullopt;
  const KeyFrame& cur = keyframes_[static_cast<std::size_t>(keyframe)];
  // candidates: old keyframes of this map near the new one, looking the same way, that
  // share no point with it (a place the map does not know it has seen again)
  std::vector<bool> linked(keyframes_.size(), false);
  linked[static_cast<std::size_t>(keyframe)] = true;
  for (const auto& [k, n] : covisible(keyframe)) linked[static_cast<std::size_t>(k)] = true;
  // with map_merge, also the keyframes of older maps (any age: they never share a point)
  const double min_cos = std::cos(degToRad(params_.loop_max_angle_deg));
  std::vector<std::pair<double, int>> near;
  for (int k = 0; k < keyframe; ++k) {
    const KeyFrame& kf = keyframes_[static_cast<std::size_t>(k)];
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
    for (const auto& [kk, n] : covisible(k)) {
      if (place.size() >= 10) break;
      if (!linked[static_cast<std::size_t>(kk)] && keyframes_[static_cast<std::size_t>(kk)].map ==
                                                       keyframes_[static_cast<std::size_t>(k)].map)
        place.push_back(kk);
    }
    const std::vector<int> pts = pointsOf(place);
    // with the keyframe's tilt and heading priors: the place's matches are few and weak
    // (a third right), and without the heading prior a wrong loop turned l2's map by
    // degrees; the gyro's heading drifts far less than such a match set can err
    PointAlignment a =
        alignToPoints(cur.keypoints, cur.descriptors, cur.depth, cur.right_x, pts, cur.tilt,
                      cur.T_c_w, params_.loop_min_inliers, params_.loop_search_radius_px);
    log::debug("loop: keyframe ", keyframe, " candidate ", k, " at ", d, " m: ", pts.size(),
               " points, ", a.point.size(), " matched, ", a.ransac_inliers, " RANSAC inliers, ",
               a.inliers, " pose inliers");
    if (!a.ok) continue;
    // matched again near the projections from the aligned pose: the wide search's few
    // right matches become many, and the alignment that of all of them
    const PointAlignment refined =
        alignToPoints(cur.keypoints, cur.descriptors, cur.depth, cur.right_x, pts, cur.tilt,
                      a.T_c_w, params_.loop_min_inliers, params_.wide_search_radius_px);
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
    if (keyframes_[static_cast<std::size_t>(k)].map == cur.map) {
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

void OrbSlam::correctLoop(int keyframe, int candidate, const PointAlignment& matches) {
  // pose graph: the keyframes of this map from the candidate on are free, the candidate
  // and any older keyframe they are linked to fixed; edges are the current relative poses
  // (sequential, and to the most covisible keyframes) plus the loop's
  const int map = keyframes_[static_cast<std::size_t>(keyframe)].map;
  std::vector<int> node(keyframes_.size(), -1);
  PoseGraph graph;
  std::vector<int> ids;
  auto addNode = [&](int k, bool fixed) {
    if (node[static_cast<std::size_t>(k)] >= 0) return node[static_cast<std::size_t>(k)];
    node[static_cast<std::size_t>(k)] = static_cast<int>(ids.size());
    ids.push_back(k);
    graph.T_w_c.push_back(keyframes_[static_cast<std::size_t>(k)].T_c_w.inverse());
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
    if (keyframes_[static_cast<std::size_t>(k)].map == map) addNode(k, k == candidate);
  }
  int previous = -1;
  for (int k = candidate; k <= keyframe; ++k) {
    if (keyframes_[static_cast<std::size_t>(k)].map != map) continue;
    if (previous >= 0)
      addEdge(node[static_cast<std::size_t>(previous)], node[static_cast<std::size_t>(k)]);
    previous = k;
    if (k == candidate) continue;
    int added = 0;
    for (const auto& [n, shared] : covisible(k)) {
      if (added >= params_.loop_graph_neighbours) break;
      if (keyframes_[static_cast<std::size_t>(n)].map != map || n >= k || n == previous)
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
  std::vector<bool> moved(keyframes_.size(), false);
  for (std::size_t n = 0; n < ids.size(); ++n) {
    if (graph.fixed[n]) continue;
    KeyFrame& kf = keyframes_[static_cast<std::size_t>(ids[n])];
    kf.T_c_w = graph.T_w_c[n].inverse();
    kf.tilt = kf.tilt.inMovedWorld(graph.T_w_c[n].linear() * before[n].linear().transpose());
    moved[static_cast<std::size_t>(ids[n])] = true;
  }
  for (MapPoint& mp : points_) {
    if (mp.bad || mp.temporary || !moved[static_cast<std::size_t>(mp.first_keyframe)]) continue;
    const std::size_t n =
        static_cast<std::size_t>(node[static_cast<std::size_t>(mp.first_keyframe)]);
    mp.p_w = graph.T_w_c[n] * (before[n].inverse() * mp.p_w);
  }
  joinLoopMatches(keyframe, matches);
}

void OrbSlam::mergeMaps(int keyframe, int candidate, const SE3& T_new_old,
                        const PointAlignment& matches) {
  // the current map is one rigid body off the old one by the drift since the new start:
  // its keyframes and points move together, and it takes the old map's label
  const int from = keyframes_[static_cast<std::size_t>(keyframe)].map,
            to = keyframes_[static_cast<std::size_t>(candidate)].map;
  const SE3 T_old_new = T_new_old.inverse();
  for (MapPoint& mp : points_) {
    if (mp.bad || mp.temporary ||
        keyframes_[static_cast<std::size_t>(mp.first_keyframe)].map != from)
      continue;
    mp.p_w = T_new_old * mp.p_w;
    mp.normal = T_new_old.linear() * mp.normal;
  }
  for (KeyFrame& kf : keyframes_) {
    if (kf.map != from) continue;
    kf.T_c_w = kf.T_c_w * T_old_new;
    kf.tilt = kf.tilt.inMovedWorld(T_new_old.linear());
    kf.map = to;
  }
  map_ = to;
  joinLoopMatches(keyframe, matches);
}

void OrbSlam::joinLoopMatches(int keyframe, const PointAlignment& matches) {
  // the loop's matches are one landmark each: the new keyframe's points join the old ones
  KeyFrame& cur = keyframes_[static_cast<std::size_t>(keyframe)];
  for (std::size_t m = 0; m < matches.point.size(); ++m) {
    if (!matches.inlier[m]) continue;
    const int old_point = matches.point[m], kp = matches.keypoint[m];
    if (points_[static_cast<std::size_t>(old_point)].bad) continue;
    const int mine = cur.points[static_cast<std::size_t>(kp)];
    if (mine == old_point) continue;
    const auto& obs = points_[static_cast<std::size_t>(old_point)].observations;
    if (std::any_of(obs.begin(), obs.end(), [&](const auto& o) { return o.first == keyframe; }))
      continue;
    if (mine >= 0) {
      replacePoint(mine, old_point);
    } else {
      cur.points[static_cast<std::size_t>(kp)] = old_point;
      points_[static_cast<std::size_t>(old_point)].observations.emplace_back(keyframe, kp);
      std::sort(points_[static_cast<std::size_t>(old_point)].observations.begin(),
                points_[static_cast<std::size_t>(old_point)].observations.end());
    }
  }
  localBundleAdjustment(keyframe);
  last_points_.clear();
  for (int p : cur.points) {
    if (p >= 0 && !points_[static_cast<std::size_t>(p)].bad) last_points_.push_back(p);
  }
}

void OrbSlam::fuseDuplicates(Frame& frame) {
  // a point that matched the same keypoint as an inlier and agrees with it is the same
  // landmark mapped twice: the one with fewer observations joins the other
  for (const auto& [kp, other] : frame.duplicates) {
    const int winner = frame.match[static_cast<std::size_t>(kp)];
    if (winner < 0 || winner == other || points_[static_cast<std::size_t>(other)].bad ||
        points_[static_cast<std::size_t>(winner)].bad) {
      continue;
    }
    const cv::KeyPoint& key = frame.keypoints[static_cast<std::size_t>(kp)];
    const ImageObservation obs = observation(key, -1.0);
    if (reprojectionChi2(camera_, frame.T_c_w, points_[static_cast<std::size_t>(other)].p_w, obs) >
        kChi2Mono)
      continue;
    const bool keep_winner = points_[static_cast<std::size_t>(winner)].observations.size() >=
                             points_[static_cast<std::size_t>(other)].observations.size();
    const int keep = keep_winner ? winner : other, drop = keep_winner ? other : winner;
    replacePoint(drop, keep);
    frame.match[static_cast<std::size_t>(kp)] = keep;
  }
  frame.duplicates.clear();
}

void OrbSlam::replacePoint(int drop, int keep) {
  MapPoint& d = points_[static_cast<std::size_t>(drop)];
  MapPoint& k = points_[static_cast<std::size_t>(keep)];
  for (const auto& [kf, kp] : d.observations) {
    KeyFrame& key = keyframes_[static_cast<std::size_t>(kf)];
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

bool OrbSlam::needKeyframe(const Frame& frame) const {
  if (frames_since_keyframe_ >= params_.keyframe_max_frames) return true;
  if (frames_since_keyframe_ < params_.keyframe_min_frames) return false;
  // the newest keyframe's points that other keyframes confirm
  int reference = 0;
  for (int p : keyframes_.back().points) {
    if (p >= 0 && points_[static_cast<std::size_t>(p)].observations.size() >= 2) ++reference;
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

int OrbSlam::createPoint(const KeyFrame& kf, int kf_id, int keypoint) {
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
  points_.push_back(mp);
  return static_cast<int>(points_.size()) - 1;
}

void OrbSlam::updatePointDescriptor(MapPoint& p) const {
  // the observation descriptor with the least median distance to the others
  std::vector<Descriptor> ds;
  for (const auto& [kf, kp] : p.observations)
    ds.push_back(
        keyframes_[static_cast<std::size_t>(kf)].descriptors[static_cast<std::size_t>(kp)]);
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

void OrbSlam::insertKeyframe(const Frame& frame, std::int64_t index, bool adjust) {
  ++times_.keyframes;
  const int id = static_cast<int>(keyframes_.size());
  KeyFrame kf;
  kf.frame = index;
  kf.map = map_;
  kf.T_c_w = frame.T_c_w;
  kf.tilt = frame.tilt;
  kf.keypoints = frame.keypoints;
  kf.descriptors = frame.descriptors;
  kf.right_x = frame.right_x;
  kf.depth = frame.depth;
  kf.points = frame.match;
  keyframes_.push_back(std::move(kf));
  const KeyFrame& k = keyframes_.back();
  for (std::size_t i = 0; i < k.points.size(); ++i) {
    const int p = k.points[i];
    if (p < 0) continue;
    MapPoint& mp = points_[static_cast<std::size_t>(p)];
    mp.observations.emplace_back(id, static_cast<int>(i));
    updatePointDescriptor(mp);
    Vec3 n = Vec3::Zero();
    for (const auto& [kfi, kpi] : mp.observations)
      n += (mp.p_w - keyframes_[static_cast<std::size_t>(kfi)].center()).normalized();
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
    const int p = createPoint(k, id, i);
    keyframes_.back().points[si] = p;
    recent_points_.push_back(p);
    taken.push_back(si);
  }
  frames_since_keyframe_ = 0;
  last_points_.clear();
  for (int p : keyframes_.back().points) {
    if (p >= 0) last_points_.push_back(p);
  }
  cullRecentPoints();
  if (id > 0 && adjust) localBundleAdjustment(id);
}

ImageObservation OrbSlam::observation(const cv::KeyPoint& kp, double right_x) const {
  const double scale = std::pow(params_.stereo.scale_factor, kp.octave);
  const double sigma = params_.pixel_sigma_px * scale, sigma_d = params_.disparity_sigma_px * scale;
  return {Vec2(kp.pt.x, kp.pt.y), right_x, 1.0 / (sigma * sigma),
          sigma_d > 0.0 ? 1.0 / (sigma_d * sigma_d) : 0.0};
}

void OrbSlam::markBad(int point) {
  MapPoint& mp = points_[static_cast<std::size_t>(point)];
  mp.bad = true;
  for (const auto& [kf, kp] : mp.observations)
    keyframes_[static_cast<std::size_t>(kf)].points[static_cast<std::size_t>(kp)] = -1;
  mp.observations.clear();
}

void OrbSlam::cullRecentPoints() {
  const int current = static_cast<int>(keyframes_.size()) - 1;
  std::vector<int> keep;
  for (int p : recent_points_) {
    MapPoint& mp = points_[static_cast<std::size_t>(p)];
    if (mp.bad) continue;
    const int age = current - mp.first_keyframe;
    if (static_cast<double>(mp.found) < params_.min_found_ratio * mp.visible ||
        (age >= params_.cull_after_keyframes && mp.observations.size() < 2)) {
      markBad(p);
    } else if (age < params_.cull_after_keyframes) {
      keep.push_back(p);
    }
  }
  recent_points_ = std::move(keep);
}

void OrbSlam::localBundleAdjustment(int keyframe) {
  std::vector<int> window{keyframe};
  for (const auto& [kf, n] : covisible(keyframe)) {
    if (static_cast<int>(window.size()) >= params_.ba_window) break;
    window.push_back(kf);
  }
  const std::vector<int> point_ids = pointsOf(window);
  // fixed keyframes: the others that see these points, most shared first
  std::map<int, int> shared;
  for (int p : point_ids) {
    for (const auto& [kf, kp] : points_[static_cast<std::size_t>(p)].observations) {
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
    bp.T_c_w.push_back(keyframes_[static_cast<std::size_t>(poses[i])].T_c_w);
    bp.tilt.push_back(keyframes_[static_cast<std::size_t>(poses[i])].tilt);
  }
  bp.fixed = fixed;
  std::vector<std::pair<int, int>> edge_obs;  // (keyframe, keypoint) of each edge
  for (std::size_t j = 0; j < point_ids.size(); ++j) {
    const MapPoint& mp = points_[static_cast<std::size_t>(point_ids[j])];
    bp.p_w.push_back(mp.p_w);
    for (const auto& [kf, kp] : mp.observations) {
      const auto it = pose_index.find(kf);
      if (it == pose_index.end()) continue;
      const KeyFrame& k = keyframes_[static_cast<std::size_t>(kf)];
      const cv::KeyPoint& key = k.keypoints[static_cast<std::size_t>(kp)];
      bp.edges.push_back({it->second, static_cast<int>(j),
                          observation(key, k.right_x[static_cast<std::size_t>(kp)])});
      edge_obs.emplace_back(kf, kp);
    }
  }
  const std::vector<bool> outlier = bundleAdjust(camera_, bp, BundleOptions{params_.ba_iterations});
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!fixed[i]) keyframes_[static_cast<std::size_t>(poses[i])].T_c_w = bp.T_c_w[i];
  }
  for (std::size_t j = 0; j < point_ids.size(); ++j)
    points_[static_cast<std::size_t>(point_ids[j])].p_w = bp.p_w[j];
  // outlier observations leave the map; a point with none left is bad
  for (std::size_t e = 0; e < bp.edges.size(); ++e) {
    if (!outlier[e]) continue;
    const int p = point_ids[static_cast<std::size_t>(bp.edges[e].point)];
    MapPoint& mp = points_[static_cast<std::size_t>(p)];
    const auto [kf, kp] = edge_obs[e];
    keyframes_[static_cast<std::size_t>(kf)].points[static_cast<std::size_t>(kp)] = -1;
    mp.observations.erase(
        std::remove(mp.observations.begin(), mp.observations.end(), std::make_pair(kf, kp)),
        mp.observations.end());
    if (mp.observations.empty()) mp.bad = true;
  }
}

}  // namespace clb::estimation::orb
