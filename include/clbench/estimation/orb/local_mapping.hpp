#pragma once
/// \file The local-mapping stage of the `orb` and `gf` SLAM core (orb_slam.hpp): after a
/// tracked frame, duplicate points fused; the keyframe decision; keyframe insertion with
/// new map points from its stereo matches, culling of the recent points and local bundle
/// adjustment over its covisible keyframes (the map kept level with their tilt priors).
#include <cstdint>
#include <vector>

#include "clbench/estimation/orb/frame.hpp"
#include "clbench/estimation/orb/map.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/orb/stage_times.hpp"
#include "clbench/sensors/camera.hpp"

namespace clb::estimation::orb {

class LocalMapping {
 public:
  /// Keeps references to all but `budget` (the matching budget, see OrbSlam), which must
  /// outlive it.
  LocalMapping(Map& map, StageTimes& times, const OrbParams& params,
               const sensors::CameraParams& camera, int budget);
  LocalMapping(const LocalMapping&) = delete;
  LocalMapping& operator=(const LocalMapping&) = delete;

  /// A frame was tracked: the points that matched one of its keypoints as the same
  /// landmark merge (with `fuse`: not while a mapping job holds the map), and it counts
  /// towards keyframe_max_frames.
  void frameTracked(Frame& frame, bool fuse = true);
  bool needKeyframe(const Frame& frame) const;
  /// The frame becomes a keyframe of the current map, with new points from its stereo
  /// matches; then the recent points are culled and (`adjust`) the keyframe's
  /// neighbourhood bundle-adjusted.
  void insertKeyframe(const Frame& frame, std::int64_t index, bool adjust = true);
  void localBundleAdjustment(int keyframe);

 private:
  void cullRecentPoints();
  void fuseDuplicates(Frame& frame);

  Map& map_;
  StageTimes& times_;
  const OrbParams& params_;
  const sensors::CameraParams& camera_;
  int budget_;
  std::vector<int> recent_points_;  ///< new points still on trial (cullRecentPoints)
  int frames_since_keyframe_ = 0;
};

}  // namespace clb::estimation::orb
