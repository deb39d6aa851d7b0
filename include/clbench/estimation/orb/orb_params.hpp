#pragma once
/// \file Parameters of the `orb` estimator (our own implementation after the ORB-SLAM2
/// stereo design) and of `gf` (the same with good-feature matching and lazy stereo, after
/// Zhao & Vela's design). Files: configs/estimators/orb.yaml, gf.yaml.
#include <string>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"

namespace clb::estimation::orb {

struct OrbParams {
  OrbStereoParams stereo;  ///< the ORB stereo front end

  // tracking
  double search_radius_px = 10.0;       ///< px at level 0 (times the level's scale): projection search
  double wide_search_radius_px = 30.0;  ///< px, the retry after a failed frame
  int max_descriptor_distance = 90;     ///< largest Hamming distance of a map-point match
  double match_ratio = 0.85;            ///< best at most this times the runner-up (same level)
  double min_view_cos = 0.5;            ///< cosine of the largest angle to a point's mean view direction
  int min_inliers = 20;                 ///< quality test: fewer pose-only inliers fail the frame
  int lost_after_failures = 3;          ///< consecutive failed frames before the status is lost
  int local_keyframes = 10;             ///< covisible keyframes whose points are searched
  double reuse_radius_m = 2.5;          ///< keyframes this close to the predicted pose are searched too (map reuse)
  double reuse_max_angle_deg = 50.0;    ///< ... when their optical axes differ by less than this
  int reuse_keyframes = 6;              ///< at most this many of them, nearest first

  // keyframes and mapping
  int keyframe_max_frames = 20;      ///< a keyframe at least every this many tracked frames
  int keyframe_min_frames = 2;       ///< and not more often than this
  double keyframe_track_ratio = 0.7; ///< a keyframe when fewer inliers than this times the reference keyframe's points
  int keyframe_min_inliers = 80;     ///< or when fewer inliers than this
  double max_point_depth_m = 12.0;   ///< stereo points farther than this are not mapped
  int cull_after_keyframes = 3;      ///< a point seen by one keyframe only this many keyframes later is culled
  double min_found_ratio = 0.25;     ///< a point found in fewer than this fraction of the frames that should see it is culled
  int ba_window = 6;                 ///< keyframes optimized by local bundle adjustment (new one + covisible)
  int ba_max_fixed = 8;              ///< fixed keyframes that see the window's points (most shared first)
  int ba_iterations = 8;             ///< Levenberg-Marquardt iterations of local bundle adjustment

  // relocalization
  int reloc_keyframes = 6;     ///< keyframes tried, nearest the predicted pose first
  int reloc_iterations = 100;  ///< RANSAC iterations (3-point rigid alignment)
  int reloc_min_inliers = 30;  ///< inliers after pose-only optimization to accept

  void visit(config::Visitor& v);
};

/// `gf`: `orb` plus good-feature matching under a budget and lazy stereo.
struct GfParams : OrbParams {
  int match_budget = 100;  ///< map points matched per frame, chosen by pose information
  /// greedy or stochastic_greedy log-det selection of the points to match first
  std::string selection = "stochastic_greedy";
  double stochastic_epsilon = 0.1;  ///< stochastic greedy: samples per step = n / budget * ln(1 / epsilon)
  bool lazy_stereo = true;          ///< right image and stereo matching after the pose is ready, only when mapping needs them

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::orb
