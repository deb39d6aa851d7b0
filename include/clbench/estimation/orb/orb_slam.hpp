#pragma once
/// \file The visual SLAM core of `orb` and `gf` (our own implementation after the ORB-SLAM2
/// stereo design and Zhao & Vela's good-feature variant, not those programs): a map of
/// keyframes and map points built from stereo ORB features, tracking of each frame against
/// the local map from a motion prediction, keyframe insertion, point culling, covisibility,
/// local bundle adjustment, map reuse near the predicted pose and relocalization.
///
/// OrbSlam runs tracking (tracking.hpp) on each frame, and hands each new keyframe's local
/// mapping (local_mapping.hpp) and loop closing (loop_closing.hpp) to the mapping resource
/// as a job (estimation::MappingJob), as ORB-SLAM2 runs them on threads of their own. The
/// stages share the map (map.hpp), with place recognition (point_alignment.hpp) for
/// relocalization and loops. The job computes on the map as it is when it starts and keeps
/// what it changes (the new keyframe and points, the adjusted poses and points, a loop's
/// correction); tracking goes on with the old map until the job is committed, which applies
/// them (tracking's counts of each point's visible and found frames meanwhile kept). While
/// a job is running or waiting, tracking makes no keyframe, starts no new map and fuses no
/// duplicate points (ORB-SLAM's tracking waits for local mapping to accept keyframes).
///
/// Frames: world z up; T_w_c maps the left camera's optical frame (z forward, x right,
/// y down) to the world. The caller supplies a predicted T_w_c for each frame (from the
/// fusion filter's IMU propagation) and gets the tracked T_w_c back.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "clbench/core/geometry.hpp"
#include "clbench/core/random.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/orb/frame.hpp"
#include "clbench/estimation/orb/local_mapping.hpp"
#include "clbench/estimation/orb/loop_closing.hpp"
#include "clbench/estimation/orb/map.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/orb/point_alignment.hpp"
#include "clbench/estimation/orb/stage_times.hpp"
#include "clbench/estimation/orb/tracking.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/sensors/image.hpp"

namespace clb::estimation::orb {

class OrbSlam {
 public:
  /// `budget` > 0 with a `selector`: good-feature matching (gf); `lazy_stereo`: the right
  /// image is matched only when the pose is ready and mapping needs it.
  OrbSlam(const OrbParams& params, const sensors::CameraParams& camera, Rng rng, int budget = 0,
          CandidateSelector selector = {}, bool lazy_stereo = false);
  OrbSlam(const OrbSlam&) = delete;  // the stages refer to each other and to the map
  OrbSlam& operator=(const OrbSlam&) = delete;

  /// Tracks one frame from the predicted T_w_c; calls `mark.ready()` exactly once, as soon
  /// as the outcome's pose is final (the upkeep of tracking's own state follows). A new
  /// keyframe (outcome.keyframe) is handed to `mark.startMapping` unless `mark.mappingBusy()`;
  /// the first keyframe of a map is inserted at once. A loop correction a job committed
  /// since the last frame is this frame's outcome.world_correction: the map has moved by it,
  /// so the prediction (in the caller's world) is moved by it before tracking, and the
  /// outcome's T_w_c is given back in the caller's world.
  /// With `heading` (the gyro's), the frame's heading prior is its camera orientation, with
  /// its std dev added to heading_prior_sigma_deg; without, the frame has no heading prior.
  TrackOutcome process(const sensors::StereoCapture& images, std::int64_t frame,
                       const SE3& T_w_c_predicted, const std::optional<HeadingReference>& heading,
                       ReadyMark& mark);
  /// The same on one resource: `ready()` at the mark, and the mapping job run and committed
  /// inside the call.
  TrackOutcome process(const sensors::StereoCapture& images, std::int64_t frame,
                       const SE3& T_w_c_predicted, const std::optional<HeadingReference>& heading,
                       const std::function<void()>& ready);

  const std::vector<KeyFrame>& keyframes() const { return map_.keyframes; }
  const std::vector<MapPoint>& points() const { return map_.points; }
  const StageTimes& times() const { return times_; }

 private:
  class KeyframeJob;
  /// The upkeep after a tracked frame (not on the pose's path): tracking's own state, and
  /// a new keyframe's job for the mapping resource.
  void upkeep(Frame& frame, const sensors::StereoCapture& images, std::int64_t index,
              TrackOutcome& out, ReadyMark& mark);

  OrbParams params_;
  sensors::CameraParams camera_;
  StageTimes times_;
  Map map_;
  PointAligner aligner_;
  Tracking tracking_;
  LocalMapping local_mapping_;
  LoopClosing loop_closing_;
  /// the world correction of the loops committed since the last frame (new = T * old)
  std::optional<SE3> pending_correction_;
};

}  // namespace clb::estimation::orb
