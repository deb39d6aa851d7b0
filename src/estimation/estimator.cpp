#include "clbench/estimation/estimator.hpp"

#include "clbench/core/error.hpp"

namespace clb::estimation {

std::string_view statusName(EstimatorStatus s) {
  switch (s) {
    case EstimatorStatus::kInitializing:
      return "initializing";
    case EstimatorStatus::kTracking:
      return "tracking";
    case EstimatorStatus::kLost:
      return "lost";
    case EstimatorStatus::kDiverged:
      return "diverged";
  }
  return "?";
}

const sensors::CameraParams& EstimatorContext::requireCamera() const {
  CLB_CHECK(camera != nullptr, "an estimator that uses images was built without the camera");
  return *camera;
}

ImuNoise imuNoiseOf(const EstimatorContext& context) {
  return ImuNoise::of(context.imu != nullptr ? *context.imu : sensors::ImuParams{},
                      context.gravity);
}

}  // namespace clb::estimation
