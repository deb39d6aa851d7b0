#pragma once
/// \file Parameters of the estimators (the experiment part `estimator`, configs/estimators/).
#include <string>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/direct/direct_params.hpp"
#include "clbench/estimation/fusion_filter.hpp"
#include "clbench/estimation/msckf/msckf_params.hpp"
#include "clbench/estimation/orb/orb_params.hpp"
#include "clbench/estimation/sliding_window/sliding_window.hpp"

namespace clb::estimation {

/// Truth plus drift and noise (the latency-versus-drift study of the paper's Fig. 1).
struct SyntheticParams {
  double drift_percent = 1.0;
  double yaw_drift_deg_per_m = 0.1;
  double noise_sigma_p = 0.005;
  double noise_sigma_q = 0.002;
  void visit(config::Visitor& v);
};

struct EstimatorParams {
  std::string id = "delayed_truth";
  std::string start_motion = "auto";
  double start_duration_s = 10.0;
  FusionParams fusion;
  SyntheticParams synthetic;
  sliding_window::SlidingWindowParams sliding_window;
  orb::OrbParams orb;
  orb::GfParams gf;
  msckf::MsckfParams msckf;
  direct::DirectParams direct;
  void visit(config::Visitor& v);
};

}  // namespace clb::estimation
