#pragma once
/// \file The `orb` and `gf` estimators: the visual SLAM core (orb_slam.hpp) loosely
/// coupled with the IMU through the fusion filter (FusedPoseEstimator). Each frame is
/// tracked from the constant-velocity model of the tracked poses (`tracking_prior:
/// motion_model`, the published design), or from the filter's IMU-propagated pose at its
/// capture time with the filter's tilt and the gyro's heading as priors (`imu`); the tracked left
/// camera pose is turned into a base_link pose (T_w_b = T_w_cl T_b_cl^-1) and fused at
/// the capture stamp. The pose is marked ready before the upkeep; a new keyframe's local
/// mapping and loop closing (the published design's mapping threads) go to the mapping
/// resource as a job (estimation::MappingJob); `gf` also defers the right image and
/// stereo matching (lazy stereo) and matches a budget of good features.
#include <memory>

#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/orb/orb_params.hpp"

namespace clb::estimation::orb {

std::unique_ptr<Estimator> makeOrbEstimator(const EstimatorContext& context,
                                            const OrbEstimatorParams& params);
std::unique_ptr<Estimator> makeGfEstimator(const EstimatorContext& context, const GfParams& params);

}  // namespace clb::estimation::orb
