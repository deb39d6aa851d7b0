#include "clbench/estimation/estimator.hpp"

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

ImuNoise imuNoiseOf(const EstimatorContext& context) {
  return ImuNoise::of(context.imu != nullptr ? *context.imu : sensors::ImuParams{},
                      context.gravity);
}

}  // namespace clb::estimation
