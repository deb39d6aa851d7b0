#include "clbench/estimation/msckf/msckf_params.hpp"

namespace clb::estimation::msckf {

void MsckfParams::visit(config::Visitor& v) {
  using config::atLeast;
  using config::positive;
  v.field("max_clones", max_clones,
          {.doc = "sliding window length (camera clones)", .rule = config::inRange(2, 100)});
  v.field("min_track_length", min_track_length,
          {.doc = "clones a feature track needs to be used in an update",
           .rule = config::inRange(2, 100)});
  v.field("max_tracks_per_update", max_tracks_per_update,
          {.doc = "longest feature tracks used per frame (bounds the update's cost)",
           .rule = config::inRange(1, 10000)});
  v.field("pixel_sigma_px", pixel_sigma_px,
          {.unit = "px", .doc = "noise of a feature position, each axis", .rule = positive()});
  v.field("chi2_gating", chi2_gating,
          {.doc = "reject a feature whose projected residual fails the 95 % chi-square test"});
  v.field(
      "triangulation_iterations", triangulation_iterations,
      {.doc = "Gauss-Newton iterations of a feature position", .rule = config::inRange(1, 100)});
  v.field("min_depth_m", min_depth_m,
          {.unit = "m", .doc = "nearest accepted feature depth, each camera", .rule = positive()});
  v.field(
      "max_depth_m", max_depth_m,
      {.unit = "m", .doc = "farthest accepted feature depth, anchor camera", .rule = positive()});
  v.field("max_reprojection_px", max_reprojection_px,
          {.unit = "px",
           .doc = "largest RMS reprojection error of a triangulated track",
           .rule = positive()});
  v.field(
      "lost_after_s", lost_after_s,
      {.unit = "s",
       .doc =
           "time without an accepted visual update after which the status is lost (the controller "
           "steers on the IMU propagation, or stops: the experiment's on_loss); tracking resumes "
           "with the next accepted update",
       .rule = positive()});
  v.field("initial_sigma_p", initial_sigma_p,
          {.unit = "m", .doc = "start position", .rule = positive()});
  v.field("initial_sigma_v", initial_sigma_v,
          {.unit = "m/s", .doc = "start velocity", .rule = positive()});
  v.field("initial_sigma_tilt", initial_sigma_tilt,
          {.unit = "rad", .doc = "start roll and pitch", .rule = positive()});
  v.field("initial_sigma_yaw", initial_sigma_yaw,
          {.unit = "rad", .doc = "start yaw", .rule = positive()});
  v.field("initial_sigma_bg", initial_sigma_bg,
          {.unit = "rad/s", .doc = "start gyro bias (mean zero)", .rule = positive()});
  v.field("initial_sigma_ba", initial_sigma_ba,
          {.unit = "m/s^2", .doc = "start accelerometer bias (mean zero)", .rule = positive()});
  v.field("klt", klt, {.doc = "stereo KLT front end; max_features is the feature budget"});
  v.require(min_depth_m < max_depth_m, "max_depth_m", "must exceed min_depth_m");
  v.require(min_track_length <= max_clones, "min_track_length", "must not exceed max_clones");
}

}  // namespace clb::estimation::msckf
