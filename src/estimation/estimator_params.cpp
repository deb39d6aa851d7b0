#include "clbench/estimation/estimator_params.hpp"

namespace clb::estimation {

void SyntheticParams::visit(config::Visitor& v) {
  using config::atLeast;
  v.field("drift_percent", drift_percent,
          {.unit = "%", .doc = "position drift per distance travelled", .rule = atLeast(0)});
  v.field("yaw_drift_deg_per_m", yaw_drift_deg_per_m,
          {.unit = "deg/m", .doc = "heading drift per metre", .rule = atLeast(0)});
  v.field("noise_sigma_p", noise_sigma_p,
          {.unit = "m", .doc = "white noise on each position", .rule = atLeast(0)});
  v.field("noise_sigma_q", noise_sigma_q,
          {.unit = "rad", .doc = "white noise on each orientation axis", .rule = atLeast(0)});
}

void EstimatorParams::visit(config::Visitor& v) {
  v.field("id", id,
          {.doc = "registry id: truth, delayed_truth, synthetic, msckf, sliding_window, direct, "
                  "orb, gf, or one a program registers",
           .required = true});
  v.field("start_motion", start_motion,
          {.doc = "motion before the trajectory: auto (the estimator's choice), static, circle",
           .rule = config::oneOf({"auto", "static", "circle"})});
  v.field("start_duration_s", start_duration_s,
          {.unit = "s", .doc = "length of the start phase", .rule = config::inRange(0.0, 60.0)});
  v.field("fusion", fusion, {.doc = "MSF-style fusion filter of loosely coupled estimators"});
  v.field("synthetic", synthetic, {.doc = "drift and noise of the synthetic estimator"});
  v.field("sliding_window", sliding_window,
          {.doc = "the sliding_window estimator (VINS-style optimization)"});
  v.field("orb", orb,
          {.doc = "the orb estimator (ORB-SLAM2 stereo design, docs/estimators/orb.md)"});
  v.field("gf", gf,
          {.doc = "the gf estimator (orb with good-feature matching and lazy stereo, "
                  "docs/estimators/orb.md)"});
  v.field("msckf", msckf, {.doc = "filter of the msckf estimator (docs/estimators/msckf.md)"});
  v.field("direct", direct, {.doc = "the semi-direct stereo odometry (docs/estimators/direct.md)"});
}

}  // namespace clb::estimation
