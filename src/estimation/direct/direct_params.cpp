#include "clbench/estimation/direct/direct_params.hpp"

namespace clb::estimation::direct {

void DirectParams::visit(config::Visitor& v) {
  using config::inRange;
  using config::positive;
  v.field("pyramid_levels", pyramid_levels,
          {.doc = "image pyramid levels (level 0 full resolution)", .rule = inRange(2, 6)});
  v.field("align_max_level", align_max_level,
          {.doc = "coarsest level of the sparse image alignment", .rule = inRange(0, 5)});
  v.field("align_min_level", align_min_level,
          {.doc = "finest level of the sparse image alignment", .rule = inRange(0, 5)});
  v.field("align_iterations", align_iterations,
          {.doc = "Gauss-Newton iterations per level", .rule = inRange(1, 100)});
  v.field("align_huber_k", align_huber_k,
          {.doc = "Huber threshold in robust sigmas of the photometric error", .rule = positive()});
  v.field("align_max_points", align_max_points,
          {.doc = "patches of the sparse image alignment", .rule = inRange(10, 2000)});
  v.field("max_features", max_features,
          {.doc = "map points aligned per frame", .rule = inRange(10, 2000)});
  v.field("grid_cell_px", grid_cell_px,
          {.unit = "px", .doc = "grid cell of one feature", .rule = inRange(8, 128)});
  v.field("feature_iterations", feature_iterations,
          {.doc = "iterations of the 2-D feature alignment", .rule = inRange(1, 100)});
  v.field("feature_max_shift_px", feature_max_shift_px,
          {.unit = "px", .doc = "largest correction of a reprojection", .rule = positive()});
  v.field("candidates_per_cell", candidates_per_cell,
          {.doc = "map points tried per grid cell", .rule = inRange(1, 50)});
  v.field(
      "pose_iterations", pose_iterations,
      {.doc = "Gauss-Newton iterations of the motion-only refinement", .rule = inRange(1, 100)});
  v.field("pose_outlier_px", pose_outlier_px,
          {.unit = "px", .doc = "reprojection error of an outlier", .rule = positive()});
  v.field("structure_points", structure_points,
          {.doc = "map points refined per frame", .rule = inRange(0, 2000)});
  v.field("prior_sigma_p", prior_sigma_p,
          {.unit = "m",
           .doc = "motion prior of the pose refinement: position sigma",
           .rule = positive()});
  v.field("prior_sigma_q_deg", prior_sigma_q_deg,
          {.unit = "deg", .doc = "motion prior: orientation sigma", .rule = positive()});
  v.field("min_tracked", min_tracked,
          {.doc = "fewer aligned features: lost", .rule = inRange(6, 1000)});
  v.field("keyframe_min_tracked", keyframe_min_tracked,
          {.doc = "fewer aligned features: a new keyframe", .rule = inRange(6, 2000)});
  v.field("keyframe_distance_ratio", keyframe_distance_ratio,
          {.doc = "new keyframe beyond this fraction of the median scene depth from every keyframe",
           .rule = positive()});
  v.field("keyframe_angle_deg", keyframe_angle_deg,
          {.unit = "deg", .doc = "new keyframe beyond this rotation", .rule = positive()});
  v.field("max_keyframes", max_keyframes,
          {.doc = "keyframes kept in the local map", .rule = inRange(2, 100)});
  v.field("min_corner_score", min_corner_score,
          {.doc = "least min-eigenvalue corner score of a new feature", .rule = positive()});
  v.field("stereo_min_zncc", stereo_min_zncc,
          {.doc = "least correlation of a stereo match", .rule = inRange(0.0, 1.0)});
  v.field("stereo_min_disparity_px", stereo_min_disparity_px,
          {.unit = "px", .doc = "smaller disparities go to a depth filter", .rule = positive()});
  v.field("stereo_max_disparity_px", stereo_max_disparity_px,
          {.unit = "px", .doc = "largest disparity searched", .rule = positive()});
  v.field("max_point_failures", max_point_failures,
          {.doc = "failed projections after which a point is deleted", .rule = inRange(1, 1000)});
  v.field("max_seeds", max_seeds,
          {.doc = "depth filters alive at once", .rule = inRange(0, 10000)});
  v.field("seed_converged_ratio", seed_converged_ratio,
          {.doc = "converged when sigma(inverse depth) < ratio * mean", .rule = positive()});
  v.field("seed_max_outliers", seed_max_outliers,
          {.doc = "outliers after which a depth filter is dropped", .rule = inRange(0, 100)});
  v.field("seed_min_zncc", seed_min_zncc,
          {.doc = "least correlation of an epipolar match", .rule = inRange(0.0, 1.0)});
  v.field("seed_updates_per_frame", seed_updates_per_frame,
          {.doc = "depth filters updated per frame", .rule = inRange(0, 10000)});
  v.field("relocalize_frames", relocalize_frames,
          {.doc = "frames of relocalization before the map restarts", .rule = inRange(0, 10000)});
  v.require(align_min_level <= align_max_level, "align_min_level",
            "must not exceed align_max_level");
  v.require(align_max_level < pyramid_levels, "align_max_level", "must be below pyramid_levels");
  v.require(stereo_min_disparity_px < stereo_max_disparity_px, "stereo_max_disparity_px",
            "must be above stereo_min_disparity_px");
  v.require(min_tracked <= keyframe_min_tracked, "keyframe_min_tracked",
            "must be at least min_tracked");
}

}  // namespace clb::estimation::direct
