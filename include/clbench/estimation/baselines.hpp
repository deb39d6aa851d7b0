#pragma once
/// \file The baseline estimators: `truth`, `delayed_truth` and `synthetic`. All three read
/// the truth through their own channel (truth.hpp), so a recording without ground truth
/// refuses them.
///
/// - `truth`: the true state of base_link, no delay (the open-loop reference).
/// - `delayed_truth`: the true pose at each camera frame, released by the latency model
///   (constant 0 / 30 ms: the reference's Perfect_0 / Perfect_30), fused with the IMU by
///   the fusion filter.
/// - `synthetic`: the true pose plus drift per metre travelled and white noise, released
///   by the latency model, through the fusion filter (latency-versus-drift studies).
#include "clbench/config/visitor.hpp"
#include "clbench/estimation/fusion_filter.hpp"

namespace clb::estimation {

/// `delayed_truth`'s parameters.
struct DelayedTruthParams {
  FusionParams fusion;
  void visit(config::Visitor& v);
};

/// `synthetic`'s parameters: truth plus drift and noise (the latency-versus-drift study of
/// the paper's Fig. 1).
struct SyntheticParams {
  double drift_percent = 1.0;
  double yaw_drift_deg_per_m = 0.1;
  double noise_sigma_p = 0.005;
  double noise_sigma_q = 0.002;
  FusionParams fusion;
  void visit(config::Visitor& v);
};

}  // namespace clb::estimation
