#pragma once
/// \file Parameters of the `orb` estimator (our own implementation after the ORB-SLAM2
/// stereo design) and of `gf` (the same with good-feature matching and lazy stereo, after
/// Zhao & Vela's design). Files: configs/estimators/orb.yaml, gf.yaml. Each field's unit,
/// rule and meaning are in visit() (the schema, docs/configuration.md); the comments here
/// say only why.
#include <string>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/fusion_filter.hpp"
#include "clbench/estimation/gf/good_features.hpp"

namespace clb::estimation::orb {

/// The stereo ORB front end (stereo_features.hpp).
struct OrbStereoParams {
  int features = 1000;
  int levels = 8;
  double scale_factor = 1.2;
  double blur_sigma_px = 1.5;
  /// with the equalized contrast (4 without it: the equalized image is noisier)
  int fast_threshold = 8;
  /// a dark wall's texture is a few grey levels deep and gives FAST almost nothing without it
  double contrast_clip = 2.0;
  int contrast_tiles = 8;
  int grid_cols = 16;
  int grid_rows = 10;
  double uniqueness_ratio = 0.7;
  double min_disparity_px = 0.3;
  double max_disparity_px = 120.0;
  int patch_radius_px = 7;
  int row_search_step_px = 2;
  double max_half_disparity_px = 1.0;

  void visit(config::Visitor& v);
};

/// How the last frame's stereo points that are not map points (temporary points, frame-to-
/// frame odometry) join the projection search (OrbParams::temporary_points).
enum class TemporaryPoints {
  kAlways,    ///< candidates like the map points
  kFallback,  ///< matched after all map points: under a matching budget, only where the map cannot
              ///< fill it
  kOff,       ///< never
};

/// The SLAM core of `orb` and `gf`. Its defaults are the two designs' one shared base
/// (configs/estimators/orb.yaml and gf.yaml set none of them; docs/estimators/orb.md,
/// "One base for orb and gf").
struct OrbParams {
  OrbStereoParams stereo;

  // tracking
  double pixel_sigma_px = 2.0;
  /// the right x is the left patch found along the row, so it shares the keypoint's error
  /// and the disparity is far more exact (0 is ORB-SLAM2's right x as a pixel)
  double disparity_sigma_px = 0.3;
  double search_radius_px = 10.0;
  double wide_search_radius_px = 30.0;
  int max_descriptor_distance = 100;
  double match_ratio = 0.85;
  double min_view_cos = 0.5;
  int min_inliers = 12;
  double max_prediction_offset_m = 0.08;
  int reinit_after_failures = 15;
  /// 1 s at 30 Hz on the IMU's dead reckoning, as msckf's lost_after_s (3 let the robot stand
  /// still after short losses while the path ran on; docs/estimators/orb.md "Lost after 1 s")
  int lost_after_failures = 30;
  double tilt_prior_sigma_deg = 0.1;
  double heading_prior_sigma_deg = 0.3;  // added to the gyro's own (GyroAttitude::sigmaRad)
  TemporaryPoints temporary_points = TemporaryPoints::kFallback;
  int local_keyframes = 10;
  double reuse_radius_m = 2.5;
  double reuse_max_angle_deg = 50.0;
  int reuse_keyframes = 6;

  // keyframes and mapping
  int keyframe_max_frames = 20;
  int keyframe_min_frames = 3;
  double keyframe_track_ratio = 0.5;
  int keyframe_min_inliers = 100;
  double max_point_depth_m = 12.0;
  double min_point_gap_px = 3.0;
  int cull_after_keyframes = 3;
  double min_found_ratio = 0.25;
  int ba_window = 6;
  int ba_max_fixed = 8;
  int ba_iterations = 8;

  // relocalization
  int reloc_keyframes = 6;
  int reloc_iterations = 100;
  int reloc_min_inliers = 30;
  int reloc_max_descriptor_distance = 50;
  double reloc_max_jump_m = 1.0;
  bool reloc_from_tracking = true;
  double reloc_jump_growth_mps = 0.5;

  // loop closure
  bool loop_closure = true;
  int loop_min_age_frames = 450;
  double loop_radius_m = 4.0;
  double loop_max_angle_deg = 45.0;
  int loop_candidates = 3;
  double loop_search_radius_px = 120.0;
  int loop_min_inliers = 12;
  double loop_max_correction_m = 3.0;
  double loop_max_correction_deg = 15.0;
  int loop_cooldown_keyframes = 5;
  int loop_graph_neighbours = 3;
  bool map_merge = true;

  void visit(config::Visitor& v);
};

/// `orb`'s parameters: the SLAM core's fields, `tracking_prior`, then `fusion`.
struct OrbEstimatorParams {
  OrbParams slam;
  /// motion_model: no IMU in tracking (tilt_prior_sigma_deg and heading_prior_sigma_deg
  /// then do not apply)
  TrackingPrior tracking_prior = TrackingPrior::kMotionModel;
  FusionParams fusion;
  void visit(config::Visitor& v);
};

/// `gf`'s parameters: orb's, as the member `orb`, plus good-feature matching under a budget
/// and lazy stereo.
struct GfParams {
  OrbEstimatorParams orb;
  /// the matching budget and the log-det selection (estimation/gf/good_features.hpp)
  gf::GoodFeatureParams good_features;
  bool lazy_stereo = true;

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::orb
