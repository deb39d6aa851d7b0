#pragma once
/// \file The `direct` estimator: the semi-direct stereo odometry (odometry.hpp) loosely
/// coupled with the fusion filter. Each frame's motion prior is the constant-velocity model
/// of the odometry's own poses (`tracking_prior: motion_model`), or the last visual pose
/// moved by the filter's IMU-predicted motion since that frame (`imu`); the measured
/// left-camera pose goes to the filter as a base_link pose (T_w_b = T_w_cl T_b_cl^-1)
/// stamped at capture.
/// Status kLost while the odometry is lost (relocalizing or restarting its map).
#include <memory>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/direct/direct_params.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/fused_pose_estimator.hpp"
#include "clbench/estimation/fusion_filter.hpp"

namespace clb::estimation::direct {

/// `direct`'s parameters: the odometry's fields, `tracking_prior`, then `fusion`.
struct DirectEstimatorParams {
  DirectParams odometry;
  TrackingPrior tracking_prior = TrackingPrior::kMotionModel;
  FusionParams fusion;
  void visit(config::Visitor& v);
};

std::unique_ptr<Estimator> makeDirectEstimator(const EstimatorContext& context,
                                               const DirectEstimatorParams& params);

}  // namespace clb::estimation::direct
