#pragma once
/// \file Parameters of the `msckf` estimator (configs/estimators/msckf.yaml).
#include "clbench/config/visitor.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"

namespace clb::estimation::msckf {

/// The filter's tuning. The IMU noise densities and gravity are not configured here: an
/// episode takes them from the experiment's IMU part, so filter and sensor agree.
struct MsckfParams {
  int max_clones = 12;
  int min_track_length = 3;
  int max_tracks_per_update = 40;
  double pixel_sigma_px = 1.0;
  bool chi2_gating = true;
  int triangulation_iterations = 10;
  double min_depth_m = 0.2;
  double max_depth_m = 40.0;
  double max_reprojection_px = 4.0;
  double lost_after_s = 1.0;
  double initial_sigma_p = 1e-3;
  double initial_sigma_v = 1e-2;
  double initial_sigma_tilt = 1e-3;
  double initial_sigma_yaw = 1e-3;
  double initial_sigma_bg = 1e-3;
  double initial_sigma_ba = 2e-2;
  klt::KltParams klt;

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::msckf
