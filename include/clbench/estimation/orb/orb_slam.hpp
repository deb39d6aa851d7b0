#pragma once
/// \file The visual SLAM core of `orb` and `gf` (our own implementation after the ORB-SLAM2
/// stereo design and Zhao & Vela's good-feature variant, not those programs): a map of
/// keyframes and map points built from stereo ORB features, tracking of each frame against
/// the local map from a motion prediction, keyframe insertion, point culling, covisibility,
/// local bundle adjustment, map reuse near the predicted pose and relocalization.
///
/// OrbSlam runs the stages in order on each frame: tracking (tracking.hpp), local mapping
/// (local_mapping.hpp) and loop closing (loop_closing.hpp), on the map they share
/// (map.hpp), with place recognition (point_alignment.hpp) for relocalization and loops.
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

  /// Tracks one frame from the predicted T_w_c; calls `ready()` exactly once, as soon as
  /// the outcome's pose is final (the map upkeep follows).
  /// With `heading` (the gyro's), the frame's heading prior is its camera orientation, with
  /// its std dev added to heading_prior_sigma_deg; without, the frame has no heading prior.
  TrackOutcome process(const sensors::StereoCapture& images, std::int64_t frame,
                       const SE3& T_w_c_predicted, const std::optional<HeadingReference>& heading,
                       const std::function<void()>& ready);

  const std::vector<KeyFrame>& keyframes() const { return map_.keyframes; }
  const std::vector<MapPoint>& points() const { return map_.points; }
  const StageTimes& times() const { return times_; }

 private:
  /// The map upkeep after a tracked frame (not on the pose's path): local mapping, and
  /// loop closing after a new keyframe.
  void upkeep(Frame& frame, const sensors::StereoCapture& images, std::int64_t index,
              TrackOutcome& out);

  OrbParams params_;
  sensors::CameraParams camera_;
  StageTimes times_;
  Map map_;
  PointAligner aligner_;
  Tracking tracking_;
  LocalMapping local_mapping_;
  LoopClosing loop_closing_;
};

}  // namespace clb::estimation::orb
