#pragma once
/// \file Parameters of the `orb` estimator (our own implementation after the ORB-SLAM2
/// stereo design) and of `gf` (the same with good-feature matching and lazy stereo, after
/// Zhao & Vela's design). Files: configs/estimators/orb.yaml, gf.yaml.
#include <string>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/gf/good_features.hpp"

namespace clb::estimation::orb {

/// The stereo ORB front end (stereo_features.hpp).
struct OrbStereoParams {
  int features = 1000;          ///< ORB features asked per image
  int levels = 8;               ///< pyramid levels
  double scale_factor = 1.2;    ///< pyramid scale between levels
  double blur_sigma_px = 1.5;   ///< px, Gaussian blur before everything (0: none); without it most FAST corners are pixel noise
  int fast_threshold = 4;      ///< FAST threshold (lower = more corners in low texture)
  /// clip limit of a local contrast equalization (CLAHE) of the image that corners and
  /// descriptors are taken from (0: none); stereo matching keeps the blurred image. A dark
  /// wall's texture is a few grey levels deep and gives FAST almost nothing without it
  double contrast_clip = 0.0;
  int contrast_tiles = 8;       ///< CLAHE tiles across the image's width (and its height)
  int grid_cols = 16;           ///< grid for spreading features over the image
  int grid_rows = 10;
  double uniqueness_ratio = 0.7;
  double min_disparity_px = 0.3;   ///< farther points are not triangulated (~130 m at 39.6 px m)
  double max_disparity_px = 120.0; ///< nearer than bf / 120 = 0.33 m is rejected
  int patch_radius_px = 7;         ///< patch half-size of the sub-pixel refinement (px)
  int row_search_step_px = 2;      ///< row_search: the scan samples every this-many-th patch pixel in x and y
  double max_half_disparity_px = 1.0;  ///< depth-edge test: half patches' disparity off the whole patch's by more rejects the match; 0: no test

  void visit(config::Visitor& v);
};

/// How the last frame's stereo points that are not map points (temporary points, frame-to-
/// frame odometry) join the projection search (OrbParams::temporary_points).
enum class TemporaryPoints {
  kAlways,    ///< candidates like the map points
  kFallback,  ///< matched after all map points: under a matching budget, only where the map cannot fill it
  kOff,       ///< never
};

struct OrbParams {
  OrbStereoParams stereo;  ///< the ORB stereo front end

  // tracking
  double pixel_sigma_px = 2.0;          ///< px, std dev of a level-0 keypoint position (times the level's scale); the rendered noise moves FAST corners by ~1-2 px
  /// px, std dev of a level-0 stereo match's disparity (times the level's scale); the right x
  /// is the left patch found along the row, so it shares the keypoint's error and the
  /// disparity is far more exact (0: the right x as a pixel with pixel_sigma_px, as ORB-SLAM2)
  double disparity_sigma_px = 0.0;
  double search_radius_px = 10.0;       ///< px at level 0 (times the level's scale): projection search
  double wide_search_radius_px = 30.0;  ///< px, the retry after a failed frame
  int max_descriptor_distance = 100;     ///< largest Hamming distance of a map-point match
  double match_ratio = 0.85;            ///< best at most this times the runner-up (same level)
  double min_view_cos = 0.5;            ///< cosine of the largest angle to a point's mean view direction
  int min_inliers = 20;                 ///< quality test: fewer pose-only inliers fail the frame
  double max_prediction_offset_m = 0.08;  ///< quality test: a tracked camera farther than this from the IMU-propagated prediction fails the frame
  int reinit_after_failures = 15;       ///< failed frames in a row before a new start from the frame's stereo points at the predicted pose
  /// consecutive failed frames before the status is lost and the controller stops: 1 s at 30 Hz
  /// on the IMU's dead reckoning, as msckf's lost_after_s (3 let the robot stand still after
  /// short losses while the path ran on; docs/estimators/orb.md "Lost after 1 s")
  int lost_after_failures = 30;
  double tilt_prior_sigma_deg = 0.1;    ///< deg, std dev of the IMU-propagated roll and pitch as a prior in pose-only optimization and local bundle adjustment (0: none)
  /// the heading prior's reference is the gyro's orientation integrated from the start
  /// (GyroAttitude), whose own std dev grows with the gyro's noise
  double heading_prior_sigma_deg = 0.3;
  double rest_max_motion_px = 0.5;      ///< a failed frame whose keypoints moved less than this (median) from those rest_window_frames frames back shows the camera at rest: a zero-velocity update (0: never)
  int rest_window_frames = 15;          ///< how many frames back the rest test looks (0.5 s at 30 Hz: 0.5 m at 1 m/s)
  TemporaryPoints temporary_points = TemporaryPoints::kAlways;  ///< the last frame's unmapped stereo points in the projection search
  int local_keyframes = 10;             ///< covisible keyframes whose points are searched
  double reuse_radius_m = 2.5;          ///< keyframes this close to the predicted pose are searched too (map reuse)
  double reuse_max_angle_deg = 50.0;    ///< ... when their optical axes differ by less than this
  int reuse_keyframes = 6;              ///< at most this many of them, nearest first

  // keyframes and mapping
  int keyframe_max_frames = 20;      ///< a keyframe at least every this many tracked frames
  int keyframe_min_frames = 3;       ///< and not more often than this
  double keyframe_track_ratio = 0.7; ///< a keyframe when fewer inliers than this times the newest keyframe's confirmed points (seen by 2+ keyframes)
  int keyframe_min_inliers = 100;     ///< or when fewer inliers than this
  double max_point_depth_m = 12.0;   ///< stereo points farther than this are not mapped
  double min_point_gap_px = 3.0;     ///< a new point needs no mapped keypoint nearer than this in its keyframe
  int cull_after_keyframes = 3;      ///< a point seen by one keyframe only this many keyframes later is culled
  double min_found_ratio = 0.25;     ///< a point found in fewer than this fraction of the frames that should see it is culled
  int ba_window = 6;                 ///< keyframes optimized by local bundle adjustment (new one + covisible)
  int ba_max_fixed = 8;              ///< fixed keyframes that see the window's points (most shared first)
  int ba_iterations = 8;             ///< Levenberg-Marquardt iterations of local bundle adjustment

  // relocalization
  int reloc_keyframes = 6;     ///< keyframes tried, nearest the predicted pose first
  int reloc_iterations = 100;  ///< RANSAC iterations (3-point rigid alignment)
  int reloc_min_inliers = 30;  ///< inliers after pose-only optimization to accept
  int reloc_max_descriptor_distance = 50;  ///< Hamming distance of a relocalization match
  double reloc_max_jump_m = 1.5;  ///< largest distance of the recovered pose from the prediction, right after the last tracked frame
  bool reloc_from_tracking = true;  ///< a tracked pose refused only by max_prediction_offset_m, with reloc_min_inliers inliers within the bound, relocalizes
  double reloc_jump_growth_mps = 0.0;  ///< m/s: the bound grows by this per second since the last tracked frame (dead reckoning drifts)

  // loop closure
  bool loop_closure = true;          ///< after a keyframe, look for an old place it sees again and correct the map by a pose graph
  int loop_min_age_frames = 450;     ///< a loop candidate keyframe is at least this many frames older than the new one (15 s at 30 Hz)
  double loop_radius_m = 4.0;        ///< candidates within this distance of the new keyframe (the drift since the visit)
  double loop_max_angle_deg = 45.0;  ///< ... whose optical axes differ by less than this
  int loop_candidates = 3;           ///< at most this many candidates tried per keyframe, nearest first
  double loop_search_radius_px = 120.0;  ///< px, loop matches within this of the point's projection from the drifted pose
  int loop_min_inliers = 12;         ///< 3D-3D RANSAC and pose-only inliers of an accepted loop (the guided matches are 20-40, a third of them right)
  double loop_max_correction_m = 3.0;    ///< largest position correction of an accepted loop
  double loop_max_correction_deg = 15.0; ///< largest rotation correction of an accepted loop
  int loop_cooldown_keyframes = 5;   ///< keyframes after a loop closure before the next search
  int loop_graph_neighbours = 3;     ///< covisibility edges per keyframe in the pose graph, besides the sequential one
  bool map_merge = true;             ///< loop candidates include older maps (before a new start); a match moves the current map onto the old one

  void visit(config::Visitor& v);
};

/// `gf`: `orb` plus good-feature matching under a budget and lazy stereo.
struct GfParams : OrbParams {
  /// the matching budget and the log-det selection (estimation/gf/good_features.hpp)
  gf::GoodFeatureParams good_features;
  bool lazy_stereo = true;  ///< right image and stereo matching after the pose is ready, only when mapping needs them

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::orb
