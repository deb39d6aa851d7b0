#pragma once
/// \file The baseline estimators: `truth`, `delayed_truth` and `synthetic`.
///
/// - `truth`: the true state of base_link, no delay (the open-loop reference).
/// - `delayed_truth`: the true pose at each camera frame, released by the latency model
///   (constant 0 / 30 ms: the reference's Perfect_0 / Perfect_30), fused with the IMU by
///   the fusion filter.
/// - `synthetic`: the true pose plus drift per metre travelled and white noise, released
///   by the latency model, through the fusion filter (latency-versus-drift studies).
#include <memory>

#include "clbench/estimation/estimator.hpp"

namespace clb::estimation {

std::unique_ptr<Estimator> makeTruthEstimator(const EstimatorContext& context);
std::unique_ptr<Estimator> makeDelayedTruthEstimator(const EstimatorContext& context);
std::unique_ptr<Estimator> makeSyntheticEstimator(const EstimatorContext& context);

}  // namespace clb::estimation
