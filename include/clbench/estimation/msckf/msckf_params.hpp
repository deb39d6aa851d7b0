#pragma once
/// \file Parameters of the `msckf` estimator (configs/estimators/msckf.yaml).
#include "clbench/config/visitor.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"

namespace clb::estimation::msckf {

/// The filter's tuning. The IMU noise densities and gravity are not configured here: an
/// episode takes them from the experiment's IMU part, so filter and sensor agree.
struct MsckfParams {
  int max_clones = 12;              ///< sliding window length (camera clones)
  int min_track_length = 3;         ///< clones a track needs to be used in an update
  int max_tracks_per_update = 40;   ///< longest tracks used per frame; the others wait or are dropped
  double pixel_sigma_px = 1.0;         ///< px, noise of a feature position (each axis)
  bool chi2_gating = true;          ///< Mahalanobis test of each feature's projected residual
  int triangulation_iterations = 10;  ///< Gauss-Newton iterations of a feature's position
  double min_depth_m = 0.2;           ///< m, nearest accepted feature depth (each camera)
  double max_depth_m = 40.0;          ///< m, farthest accepted feature depth (anchor camera)
  double max_reprojection_px = 4.0; ///< px, largest RMS reprojection error of a triangulated track
  double lost_after_s = 1.0;        ///< s without an accepted visual update after which the status is lost
  double initial_sigma_p = 1e-3;    ///< m, start position
  double initial_sigma_v = 1e-2;    ///< m/s, start velocity
  double initial_sigma_tilt = 1e-3; ///< rad, start roll and pitch
  double initial_sigma_yaw = 1e-3;  ///< rad, start yaw
  double initial_sigma_bg = 1e-3;   ///< rad/s, start gyro bias (mean zero)
  double initial_sigma_ba = 2e-2;   ///< m/s^2, start accelerometer bias (mean zero)
  klt::KltParams klt;               ///< the stereo KLT front end (max_features: the feature budget)

  void visit(config::Visitor& v);
};

}  // namespace clb::estimation::msckf
