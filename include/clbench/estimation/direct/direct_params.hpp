#pragma once
/// \file Parameters of the `direct` estimator: our own implementation of a semi-direct
/// stereo visual odometry after the published SVO 2.0 design (Forster et al., 2017).
#include "clbench/config/visitor.hpp"

namespace clb::estimation::direct {

struct DirectParams {
  // ---- image pyramid and sparse image alignment (frame to frame)
  int pyramid_levels = 4;
  int align_max_level = 3;
  int align_min_level = 1;
  int align_iterations = 12;
  double align_huber_k = 1.345;
  int align_max_points = 150;

  // ---- feature alignment (each map point against its reference keyframe)
  int max_features = 150;
  int grid_cell_px = 24;
  int feature_iterations = 12;
  double feature_max_shift_px = 6.0;
  int candidates_per_cell = 3;

  // ---- pose and structure refinement
  int pose_iterations = 8;
  double pose_outlier_px = 2.0;
  int structure_points = 20;
  /// the motion prior (SVO 2.0's motion priors) in the pose refinement: sigma of the
  /// prior pose's position and orientation, relative to a 1-px reprojection error
  double prior_sigma_p = 0.01;
  double prior_sigma_q_deg = 0.2;

  // ---- mapping
  int min_tracked = 15;
  int keyframe_min_tracked = 60;
  double keyframe_distance_ratio = 0.12;
  double keyframe_angle_deg = 12.0;
  int max_keyframes = 10;
  double min_corner_score = 1.0;
  double stereo_min_zncc = 0.8;
  double stereo_min_disparity_px = 1.0;
  double stereo_max_disparity_px = 110.0;
  int max_point_failures = 6;

  // ---- depth filters (features stereo does not fix)
  int max_seeds = 80;
  double seed_converged_ratio = 0.02;
  int seed_max_outliers = 3;
  double seed_min_zncc = 0.8;
  int seed_updates_per_frame = 20;

  // ---- failure and recovery
  int relocalize_frames = 15;

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::direct
