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
  double drift_percent = 1.0;        ///< position drift, % of distance travelled
  double yaw_drift_deg_per_m = 0.1;  ///< heading drift per metre travelled
  double noise_sigma_p = 0.005;      ///< m, white noise on each position
  double noise_sigma_q = 0.002;      ///< rad, white noise on each orientation axis
  void visit(config::Visitor& v);
};

struct EstimatorParams {
  std::string id = "delayed_truth";  ///< registry id
  /// auto: the estimator's own choice; static; circle (v = w = pi/5).
  std::string start_motion = "auto";
  double start_duration_s = 10.0;  ///< s, length of the start phase
  FusionParams fusion;              ///< for loosely coupled estimators
  SyntheticParams synthetic;        ///< for `synthetic`
  sliding_window::SlidingWindowParams sliding_window;  ///< for `sliding_window`
  orb::OrbParams orb;               ///< for `orb`
  orb::GfParams gf;                 ///< for `gf`
  msckf::MsckfParams msckf;         ///< for `msckf`
  direct::DirectParams direct;      ///< for `direct`
  void visit(config::Visitor& v);
};

}  // namespace clb::estimation
