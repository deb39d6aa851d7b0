#include "clbench/estimation/orb/orb_slam.hpp"

#include <memory>
#include <utility>

#include "clbench/core/error.hpp"
#include "stage_timer.hpp"

namespace clb::estimation::orb {

/// A keyframe's local mapping and loop closing (DESIGN.md, "Two resources"). `run` computes
/// on the map as it is, then gives the map back as it was and keeps what it changed;
/// `commit` applies that to the map as tracking left it: the job's points, keyframe poses,
/// keyframe points and map labels replace the old ones, with the visible and found counts
/// tracking added meanwhile; the new keyframes join; a loop's correction moves tracking's
/// last-frame points and is reported with the next frame.
class OrbSlam::KeyframeJob final : public MappingJob {
 public:
  KeyframeJob(OrbSlam& slam, Frame frame, std::int64_t index)
      : slam_(slam), frame_(std::move(frame)), index_(index) {
    frame_.matching_left.release();  // the job reads features and stereo, not the image
  }

  void run() override {
    Map& map = slam_.map_;
    StageTimer timer(slam_.times_.mapping_ms);
    old_keyframes_ = map.keyframes.size();
    old_points_ = map.points.size();
    // what run gives back: the map before the job (its keyframes' changeable parts, its
    // points) and tracking's counts as the job saw them
    std::vector<KeyFrameChange> before;
    before.reserve(old_keyframes_);
    for (const KeyFrame& kf : map.keyframes) before.push_back({kf.T_c_w, kf.points, kf.map});
    std::vector<MapPoint> points_before = map.points;
    const int current_before = map.current;
    const std::vector<int> last_points_before = map.last_points;
    counts_.reserve(old_points_);
    for (const MapPoint& p : map.points) counts_.emplace_back(p.visible, p.found);

    slam_.local_mapping_.insertKeyframe(frame_, index_);
    correction_ = slam_.loop_closing_.closeLoop(static_cast<int>(map.keyframes.size()) - 1);

    // keep the results, give the old map back
    changed_ = std::move(before);
    for (std::size_t i = 0; i < old_keyframes_; ++i) {
      KeyFrame& kf = map.keyframes[i];
      std::swap(kf.T_c_w, changed_[i].T_c_w);
      std::swap(kf.points, changed_[i].points);
      std::swap(kf.map, changed_[i].map);
    }
    new_keyframes_.assign(std::make_move_iterator(map.keyframes.begin() +
                                                  static_cast<std::ptrdiff_t>(old_keyframes_)),
                          std::make_move_iterator(map.keyframes.end()));
    map.keyframes.resize(old_keyframes_);
    points_ = std::exchange(map.points, std::move(points_before));
    current_ = std::exchange(map.current, current_before);
    map.last_points = last_points_before;
    ran_ = true;
  }

  void commit() override {
    CLB_CHECK(ran_, "a keyframe job committed before it ran");
    Map& map = slam_.map_;
    StageTimer timer(slam_.times_.mapping_ms);
    // tracking appends no point and no keyframe while a job is out (it makes no keyframe,
    // starts no map, and its temporary points are gone between frames)
    CLB_CHECK(map.points.size() == old_points_ && map.keyframes.size() == old_keyframes_,
              "the map grew while a keyframe job was out");
    for (std::size_t j = 0; j < old_points_; ++j) {
      const MapPoint& tracked = map.points[j];
      MapPoint& p = points_[j];
      p.visible += tracked.visible - counts_[j].first;
      p.found += tracked.found - counts_[j].second;
      p.local_stamp = tracked.local_stamp;
      p.visible_stamp = tracked.visible_stamp;
    }
    map.points = std::move(points_);
    for (std::size_t i = 0; i < old_keyframes_; ++i) {
      KeyFrame& kf = map.keyframes[i];
      kf.T_c_w = changed_[i].T_c_w;
      kf.points = std::move(changed_[i].points);
      kf.map = changed_[i].map;
    }
    for (KeyFrame& kf : new_keyframes_) map.keyframes.push_back(std::move(kf));
    map.current = current_;
    // map.last_points stays tracking's: the points of its newest frame, all still in the map
    if (correction_) {
      slam_.tracking_.moveWorld(*correction_);
      slam_.pending_correction_ =
          slam_.pending_correction_ ? *correction_ * *slam_.pending_correction_ : *correction_;
    }
  }

 private:
  struct KeyFrameChange {
    SE3 T_c_w;
    std::vector<int> points;
    int map = 0;
  };
  OrbSlam& slam_;
  Frame frame_;
  std::int64_t index_;
  bool ran_ = false;
  std::size_t old_keyframes_ = 0, old_points_ = 0;
  std::vector<std::pair<int, int>> counts_;  // (visible, found) of each point at run
  std::vector<KeyFrameChange> changed_;      // of the old keyframes, after the job
  std::vector<KeyFrame> new_keyframes_;
  std::vector<MapPoint> points_;  // all points after the job
  int current_ = 0;
  std::optional<SE3> correction_;
};

OrbSlam::OrbSlam(const OrbParams& params, const sensors::CameraParams& camera, Rng rng, int budget,
                 CandidateSelector selector, bool lazy_stereo)
    : params_(params),
      camera_(camera),
      map_(params_, camera_),
      aligner_(map_, params_, camera_, rng),
      tracking_(map_, aligner_, times_, params_, camera_, budget, std::move(selector), lazy_stereo),
      local_mapping_(map_, times_, params_, camera_, budget),
      loop_closing_(map_, local_mapping_, aligner_, times_, params_) {}

TrackOutcome OrbSlam::process(const sensors::StereoCapture& images, std::int64_t index,
                              const SE3& T_w_c_predicted,
                              const std::optional<HeadingReference>& heading,
                              const std::function<void()>& ready) {
  // one resource: ReadyMark's own startMapping runs and commits the job in the call
  class FunctionMark final : public ReadyMark {
   public:
    explicit FunctionMark(const std::function<void()>& f) : f_(f) {}
    void ready() override { f_(); }

   private:
    const std::function<void()>& f_;
  } mark(ready);
  return process(images, index, T_w_c_predicted, heading, mark);
}

TrackOutcome OrbSlam::process(const sensors::StereoCapture& images, std::int64_t index,
                              const SE3& T_w_c_predicted_caller,
                              const std::optional<HeadingReference>& heading, ReadyMark& mark) {
  ++times_.frames;
  // a loop committed since the last frame moved the map: the caller's prediction follows
  const std::optional<SE3> correction = std::exchange(pending_correction_, std::nullopt);
  const SE3 T_w_c_predicted =
      correction ? *correction * T_w_c_predicted_caller : T_w_c_predicted_caller;
  Frame frame = tracking_.newFrame(images, T_w_c_predicted, heading);
  TrackOutcome out;
  if (map_.keyframes.empty()) {
    const bool started = tracking_.initialize(frame, index, T_w_c_predicted, out);
    mark.ready();
    if (started) {
      StageTimer timer(times_.mapping_ms);
      local_mapping_.insertKeyframe(frame, index);
      tracking_.rememberLastFrame(frame, true);
      out.keyframe = true;
    }
  } else if (tracking_.track(frame, images, index, T_w_c_predicted, out)) {
    mark.ready();
    upkeep(frame, images, index, out, mark);
  } else {
    mark.ready();
    // a new map waits while a job works on the old one (the failures go on counting)
    if (tracking_.newStartDue(frame, images, T_w_c_predicted) && !mark.mappingBusy()) {
      StageTimer timer(times_.mapping_ms);
      ++map_.current;  // the old map and the new start disagree by the drift: never mix them
      local_mapping_.insertKeyframe(frame, index, /*adjust=*/false);
      tracking_.rememberLastFrame(frame, true);
      out.keyframe = true;
      tracking_.newStartMade(index);
      ++times_.restarts;
    }
  }
  tracking_.finish(frame, out);
  if (correction) {
    out.world_correction = correction;
    if (out.state == TrackState::kTracked || out.state == TrackState::kRelocalized)
      out.T_w_c = correction->inverse() * out.T_w_c;  // the caller's world
  }
  return out;
}

void OrbSlam::upkeep(Frame& frame, const sensors::StereoCapture& images, std::int64_t index,
                     TrackOutcome& out, ReadyMark& mark) {
  const bool mapping_busy = mark.mappingBusy();
  local_mapping_.frameTracked(frame, /*fuse=*/!mapping_busy);
  tracking_.keepFrame(frame, images);
  {
    StageTimer timer(times_.mapping_ms);
    // before the job: a job committed in this call moves these points with the map
    tracking_.rememberLastFrame(frame, false);
  }
  // ORB-SLAM's tracking makes no keyframe while local mapping is busy (AcceptKeyFrames)
  if (mapping_busy || !local_mapping_.needKeyframe(frame)) return;
  out.keyframe = true;
  mark.startMapping(std::make_unique<KeyframeJob>(*this, frame, index));
}

}  // namespace clb::estimation::orb
