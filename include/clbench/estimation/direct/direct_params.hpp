#pragma once
/// \file Parameters of the `direct` estimator: our own implementation of a semi-direct
/// stereo visual odometry after the published SVO 2.0 design (Forster et al., 2017).
#include "clbench/config/visitor.hpp"

namespace clb::estimation::direct {

struct DirectParams {
  // ---- image pyramid and sparse image alignment (frame to frame)
  int pyramid_levels = 4;          ///< levels, level 0 = full resolution, each half the last
  int align_max_level = 3;         ///< coarsest level of the sparse image alignment
  int align_min_level = 1;         ///< finest level of the sparse image alignment
  int align_iterations = 12;       ///< Gauss-Newton iterations per level
  double align_huber_k = 1.345;    ///< Huber threshold, in robust sigmas of the photometric error
  int align_max_points = 150;      ///< patches used by the alignment (spread over the image)

  // ---- feature alignment (each map point against its reference keyframe)
  int max_features = 150;          ///< map points aligned per frame
  int grid_cell_px = 24;           ///< px, one feature per grid cell
  int feature_iterations = 12;     ///< iterations of the 2-D inverse-compositional alignment
  double feature_max_shift_px = 6.0;  ///< px, largest correction of a reprojection
  int candidates_per_cell = 3;     ///< map points tried per cell before giving up

  // ---- pose and structure refinement
  int pose_iterations = 8;         ///< Gauss-Newton iterations of the motion-only refinement
  double pose_outlier_px = 2.0;    ///< px, reprojection error above which a feature is dropped
  int structure_points = 20;       ///< map points refined per frame
  /// the motion prior (SVO 2.0's motion priors) in the pose refinement: sigma of the
  /// prior pose's position and orientation, relative to a 1-px reprojection error
  double prior_sigma_p = 0.01;     ///< m
  double prior_sigma_q_deg = 0.2;  ///< deg

  // ---- mapping
  int min_tracked = 15;            ///< fewer aligned features: lost
  int keyframe_min_tracked = 60;   ///< fewer aligned features: a new keyframe
  double keyframe_distance_ratio = 0.12;  ///< new keyframe beyond this fraction of the median depth
  double keyframe_angle_deg = 12.0;  ///< deg, new keyframe beyond this rotation from the nearest one
  int max_keyframes = 10;          ///< keyframes kept (the oldest is dropped)
  double min_corner_score = 1.0;   ///< least min-eigenvalue corner score (gray levels^2) of a new feature
  double stereo_min_zncc = 0.8;   ///< least normalized cross-correlation of a stereo match
  double stereo_min_disparity_px = 1.0;    ///< px, smaller disparities go to a depth filter
  double stereo_max_disparity_px = 110.0;  ///< px, searched along the row
  int max_point_failures = 6;      ///< failed projections after which a point is deleted

  // ---- depth filters (features stereo does not fix)
  int max_seeds = 80;              ///< depth filters alive at once
  double seed_converged_ratio = 0.02;  ///< converged when sigma(inverse depth) < ratio * mean
  int seed_max_outliers = 3;       ///< outlier measurements after which a filter is dropped
  double seed_min_zncc = 0.8;      ///< least correlation of an epipolar match
  int seed_updates_per_frame = 20; ///< depth filters updated per frame (round robin)

  // ---- failure and recovery
  int relocalize_frames = 15;      ///< frames relocalizing against the last keyframe before a restart

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::direct
