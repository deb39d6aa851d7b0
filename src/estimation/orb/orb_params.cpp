#include "clbench/estimation/orb/orb_params.hpp"

namespace clb::estimation::orb {

void OrbParams::visit(config::Visitor& v) {
  using config::atLeast;
  using config::inRange;
  using config::positive;
  v.field("stereo", stereo, {.doc = "ORB stereo front end"});
  v.field("pixel_sigma_px", pixel_sigma_px,
          {.unit = "px",
           .doc = "std dev of a level-0 keypoint position (times the level's scale)",
           .rule = positive()});
  v.field("disparity_sigma_px", disparity_sigma_px,
          {.unit = "px",
           .doc = "std dev of a level-0 stereo disparity (times the level's scale); 0: the right x "
                  "as a pixel with pixel_sigma_px",
           .rule = atLeast(0.0)});
  v.field("search_radius_px", search_radius_px,
          {.unit = "px", .doc = "projection search radius at level 0", .rule = positive()});
  v.field("wide_search_radius_px", wide_search_radius_px,
          {.unit = "px",
           .doc = "search radius of the retry after a failed search",
           .rule = positive()});
  v.field("max_descriptor_distance", max_descriptor_distance,
          {.doc = "largest Hamming distance of a map-point match", .rule = inRange(1, 256)});
  v.field("match_ratio", match_ratio,
          {.doc = "best match at most this times the runner-up on the same level",
           .rule = inRange(0.1, 1.0)});
  v.field("min_view_cos", min_view_cos,
          {.doc = "cosine of the largest angle to a point's mean view direction",
           .rule = inRange(-1.0, 1.0)});
  v.field(
      "min_inliers", min_inliers,
      {.doc = "quality test: fewer pose-only inliers fail the frame", .rule = inRange(6, 1000)});
  v.field("max_prediction_offset_m", max_prediction_offset_m,
          {.unit = "m",
           .doc = "quality test: a tracked camera farther than this from the IMU-propagated "
                  "prediction fails the frame",
           .rule = config::positive()});
  v.field("reinit_after_failures", reinit_after_failures,
          {.doc = "failed frames in a row before a new start: the frame's stereo points become a "
                  "keyframe at the IMU-predicted pose",
           .rule = inRange(1, 100000)});
  v.field("lost_after_failures", lost_after_failures,
          {.doc = "consecutive failed frames before the status is lost", .rule = inRange(1, 1000)});
  v.field("tilt_prior_sigma_deg", tilt_prior_sigma_deg,
          {.unit = "deg",
           .doc = "std dev of the IMU-propagated roll and pitch, a prior on each frame's and "
                  "keyframe's tilt in pose-only optimization and local bundle adjustment (0: none)",
           .rule = config::atLeast(0)});
  v.field("heading_prior_sigma_deg", heading_prior_sigma_deg,
          {.unit = "deg",
           .doc = "std dev of a frame's and keyframe's heading prior beyond the gyro's own: the "
                  "reference is the gyro's orientation integrated from the start, whose std dev "
                  "grows with its noise density and bias random walk (0: no heading prior)",
           .rule = config::atLeast(0)});
  v.choice("temporary_points", temporary_points,
           {{"always", TemporaryPoints::kAlways},
            {"fallback", TemporaryPoints::kFallback},
            {"off", TemporaryPoints::kOff}},
           {.doc = "the last frame's stereo points that are not map points (frame-to-frame "
                   "odometry) in the projection search: always, as candidates like the map points; "
                   "fallback, matched after all map points (under a matching budget only where the "
                   "map cannot fill it); off, never"});
  v.field("local_keyframes", local_keyframes,
          {.doc = "covisible keyframes whose points are searched", .rule = inRange(1, 100)});
  v.field("reuse_radius_m", reuse_radius_m,
          {.unit = "m",
           .doc = "keyframes this close to the predicted pose are searched too (map reuse)",
           .rule = atLeast(0)});
  v.field("reuse_max_angle_deg", reuse_max_angle_deg,
          {.unit = "deg",
           .doc = "largest optical-axis angle of a reused keyframe",
           .rule = inRange(0.0, 180.0)});
  v.field("reuse_keyframes", reuse_keyframes,
          {.doc = "most reused keyframes, nearest first", .rule = inRange(0, 100)});
  v.field("keyframe_max_frames", keyframe_max_frames,
          {.doc = "a keyframe at least every this many tracked frames", .rule = inRange(1, 1000)});
  v.field("keyframe_min_frames", keyframe_min_frames,
          {.doc = "keyframes at most every this many tracked frames", .rule = inRange(0, 1000)});
  v.field("keyframe_track_ratio", keyframe_track_ratio,
          {.doc = "a keyframe when the inliers fall below this times the newest keyframe's points "
                  "seen by 2+ keyframes (under gf's matching budget: at most the budget of them)",
           .rule = inRange(0.0, 1.0)});
  v.field("keyframe_min_inliers", keyframe_min_inliers,
          {.doc = "a keyframe when the inliers fall below this (under gf's matching budget: at "
                  "most half the budget)",
           .rule = atLeast(0)});
  v.field(
      "max_point_depth_m", max_point_depth_m,
      {.unit = "m", .doc = "stereo points farther than this are not mapped", .rule = positive()});
  v.field("min_point_gap_px", min_point_gap_px,
          {.unit = "px",
           .doc = "a new point needs no mapped keypoint nearer than this in its keyframe",
           .rule = atLeast(0)});
  v.field("cull_after_keyframes", cull_after_keyframes,
          {.doc = "a point still seen by one keyframe this many keyframes later is culled",
           .rule = inRange(1, 100)});
  v.field("min_found_ratio", min_found_ratio,
          {.doc = "a recent point found in fewer than this fraction of the frames that should see "
                  "it is culled",
           .rule = inRange(0.0, 1.0)});
  v.field("ba_window", ba_window,
          {.doc = "keyframes optimized by local bundle adjustment", .rule = inRange(1, 100)});
  v.field("ba_max_fixed", ba_max_fixed,
          {.doc = "fixed keyframes that see the window's points", .rule = inRange(0, 100)});
  v.field("ba_iterations", ba_iterations,
          {.doc = "iterations of local bundle adjustment", .rule = inRange(1, 100)});
  v.field("reloc_keyframes", reloc_keyframes,
          {.doc = "keyframes tried by relocalization, nearest the predicted pose first",
           .rule = inRange(1, 1000)});
  v.field("reloc_iterations", reloc_iterations,
          {.doc = "RANSAC iterations of relocalization", .rule = inRange(1, 10000)});
  v.field("reloc_min_inliers", reloc_min_inliers,
          {.doc = "inliers for relocalization to succeed", .rule = inRange(6, 1000)});
  v.field("reloc_max_descriptor_distance", reloc_max_descriptor_distance,
          {.doc = "Hamming distance of a relocalization match", .rule = inRange(1, 256)});
  v.field("reloc_max_jump_m", reloc_max_jump_m,
          {.unit = "m",
           .doc = "largest distance of a relocalized pose from the IMU prediction, right after the "
                  "last tracked frame",
           .rule = positive()});
  v.field("reloc_from_tracking", reloc_from_tracking,
          {.doc = "a tracked pose that failed only the max_prediction_offset_m test, with "
                  "reloc_min_inliers inliers and within the relocalization bound, is taken as a "
                  "relocalization (after a loss the dead-reckoned prediction is what is off)"});
  v.field("reloc_jump_growth_mps", reloc_jump_growth_mps,
          {.unit = "m/s",
           .doc = "the relocalization bound grows by this per second since the last tracked frame: "
                  "dead reckoning drifts the longer tracking is lost, and a far jump soon after a "
                  "loss is a wrong place",
           .rule = atLeast(0.0)});
  v.field("loop_closure", loop_closure,
          {.doc = "after a keyframe, look for an old place it sees again (not covisible, "
                  "loop_min_age_s older) and correct the map and the estimate by a pose graph"});
  v.field(
      "loop_min_age_frames", loop_min_age_frames,
      {.doc = "a loop candidate keyframe is at least this many frames older than the new keyframe",
       .rule = inRange(1, 100000000)});
  v.field("loop_radius_m", loop_radius_m,
          {.unit = "m",
           .doc = "loop candidates within this distance of the new keyframe",
           .rule = positive()});
  v.field("loop_max_angle_deg", loop_max_angle_deg,
          {.unit = "deg",
           .doc = "largest optical-axis angle between a loop candidate and the new keyframe",
           .rule = inRange(0.0, 180.0)});
  v.field("loop_candidates", loop_candidates,
          {.doc = "loop candidates tried per keyframe, nearest first", .rule = inRange(1, 100)});
  v.field("loop_search_radius_px", loop_search_radius_px,
          {.unit = "px",
           .doc = "a loop candidate's points are matched to keypoints within this distance of "
                  "their projection from the new keyframe's drifted pose",
           .rule = positive()});
  v.field("loop_min_inliers", loop_min_inliers,
          {.doc = "RANSAC and pose-only inliers of an accepted loop", .rule = inRange(6, 10000)});
  v.field(
      "loop_max_correction_m", loop_max_correction_m,
      {.unit = "m", .doc = "largest position correction of an accepted loop", .rule = positive()});
  v.field("loop_max_correction_deg", loop_max_correction_deg,
          {.unit = "deg",
           .doc = "largest rotation correction of an accepted loop",
           .rule = inRange(0.0, 180.0)});
  v.field(
      "loop_cooldown_keyframes", loop_cooldown_keyframes,
      {.doc = "keyframes after a loop closure before the next search", .rule = inRange(0, 100000)});
  v.field("map_merge", map_merge,
          {.doc = "loop candidates include the keyframes of older maps (a new start begins a map); "
                  "a match moves the "
                  "whole current map onto the old one, rigidly, and the two become one (needs "
                  "loop_closure)"});
  v.field(
      "loop_graph_neighbours", loop_graph_neighbours,
      {.doc =
           "covisibility edges per keyframe in the loop's pose graph, besides the sequential one",
       .rule = inRange(0, 100)});
  v.require(keyframe_min_frames <= keyframe_max_frames, "keyframe_min_frames",
            "must not exceed keyframe_max_frames");
  v.require(search_radius_px <= wide_search_radius_px, "wide_search_radius_px",
            "must be at least search_radius_px");
}

void OrbEstimatorParams::visit(config::Visitor& v) {
  slam.visit(v);
  visitTrackingPrior(v, tracking_prior);
  v.field("fusion", fusion, {.doc = kFusionFieldDoc});
}

void GfParams::visit(config::Visitor& v) {
  v.field("orb", orb, {.doc = "orb's parameters, which gf runs with"});
  v.field("good_features", good_features,
          {.doc = "matching budget and log-det selection of the points matched first"});
  v.field("lazy_stereo", lazy_stereo,
          {.doc = "right image and stereo matching after the pose is ready, only when mapping "
                  "needs them"});
}

}  // namespace clb::estimation::orb
