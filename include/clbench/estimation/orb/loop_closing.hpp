#pragma once
/// \file The loop-closing stage of the `orb` and `gf` SLAM core (orb_slam.hpp): after a
/// keyframe, candidates near it that share no point with it (of its map, or with map_merge
/// of older maps), aligned by place recognition (point_alignment.hpp); a loop in the same
/// map is corrected by a pose graph, an older map is merged by moving the current one onto
/// it; the loop's matches then join as one landmark each.
#include <optional>

#include "clbench/core/geometry.hpp"
#include "clbench/estimation/orb/local_mapping.hpp"
#include "clbench/estimation/orb/map.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/orb/point_alignment.hpp"
#include "clbench/estimation/orb/stage_times.hpp"

namespace clb::estimation::orb {

class LoopClosing {
 public:
  /// Keeps references to all, which must outlive it.
  LoopClosing(Map& map, LocalMapping& mapping, PointAligner& aligner, StageTimes& times,
              const OrbParams& params);
  LoopClosing(const LoopClosing&) = delete;
  LoopClosing& operator=(const LoopClosing&) = delete;

  /// Loop closure after keyframe `keyframe` was inserted: the correction new = T * old of
  /// the world frame, or nullopt when no loop was closed.
  std::optional<SE3> closeLoop(int keyframe);

 private:
  /// Pose graph from `candidate` on, the loop edge from `matches`, then the matches merged.
  void correctLoop(int keyframe, int candidate, const PointAlignment& matches);
  /// The current map moved rigidly by `T_new_old` (world correction) onto the older map of
  /// `candidate` and relabelled as it, then the matches merged.
  void mergeMaps(int keyframe, int candidate, const SE3& T_new_old, const PointAlignment& matches);
  /// A loop's inlier matches become one landmark each (the new keyframe's point joins the
  /// old one), then local bundle adjustment around `keyframe`.
  void joinLoopMatches(int keyframe, const PointAlignment& matches);

  Map& map_;
  LocalMapping& mapping_;
  PointAligner& aligner_;
  StageTimes& times_;
  const OrbParams& params_;
  int last_loop_keyframe_ = -1000000;
};

}  // namespace clb::estimation::orb
