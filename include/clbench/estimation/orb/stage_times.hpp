#pragma once
/// \file The per-stage CPU times and counts of the `orb` and `gf` SLAM core (orb_slam.hpp),
/// for timing logs: never part of a result.
#include <cstdint>

namespace clb::estimation::orb {

/// Thread CPU time per stage, summed over the frames (for timing logs).
struct StageTimes {
  double detect_ms = 0.0;   ///< left ORB
  double stereo_ms = 0.0;   ///< right ORB and stereo matching
  double track_ms = 0.0;    ///< local map, selection, projection search, pose-only optimization
  double mapping_ms = 0.0;  ///< keyframe, culling, local bundle adjustment
  double reloc_ms = 0.0;    ///< relocalization
  std::int64_t frames = 0;
  std::int64_t keyframes = 0;
  std::int64_t restarts = 0;  ///< new starts after reinit_after_failures failed frames
  std::int64_t loops = 0;     ///< loop closures
  std::int64_t merges = 0;    ///< maps merged into an older one
};

}  // namespace clb::estimation::orb
