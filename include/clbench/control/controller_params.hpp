#pragma once
/// \file Parameters of the path, the near-identity reference generator and the tracking law.
///
/// One struct, composed into an experiment as the part `controller`
/// (`configs/controllers/<name>.yaml`). Defaults are the reference setup's figures.
#include <string>

#include "clbench/config/visitor.hpp"

namespace clb::control {

/// How the waypoint spline is turned into an arc-length parameterized path.
struct PathParams {
  double samples_per_metre = 100.0;  ///< 1/m, arc-length table density (of polyline length)

  void visit(config::Visitor& v) {
    v.field("samples_per_metre", samples_per_metre,
            {.unit = "1/m",
             .doc = "arc-length table: spline samples per metre of polyline",
             .rule = config::inRange(1.0, 10000.0)});
  }
};

/// The near-identity reference generator (the paper's eqs. 1-4) and its limits.
struct NearIdentityParams {
  double c_p = 1.0;                  ///< 1/s^2, position gain
  double c_d = 5.0;                  ///< 1/s, velocity gain
  double c_lambda = 1.0;             ///< 1/s, rate at which the offset lambda decays to epsilon
  double epsilon = 0.01;             ///< m, final offset of the virtual point ahead of the robot
  double lambda0 = 0.1;              ///< m, initial offset lambda(0); > epsilon
  double a_max = 0.55;               ///< m/s^2, limit on |dv/dt|
  double w_dot_max = 1.78;           ///< rad/s^2, limit on |dw/dt|
  double v_max = 1.5;                ///< m/s, limit on |v|
  double w_max = 0.5;                ///< rad/s, limit on |w|
  double carrot_acceleration = 0.0;  ///< m/s^2, carrot's speed ramp at start and end; 0: none
  double output_rate_hz = 100.0;     ///< Hz, rate of the reference samples
  int substeps = 10;                 ///< RK4 steps per output sample (step = 1 / (rate * substeps))
  double settle_position_tolerance = 0.005;  ///< m, |carrot - virtual point| that counts as arrived
  double settle_speed_tolerance = 0.01;      ///< m/s and rad/s, |v| and |w| that count as stopped
  double settle_time_limit =
      60.0;  ///< s after the carrot stops; the reference ends then at the latest

  void visit(config::Visitor& v) {
    using config::positive;
    v.field("c_p", c_p, {.unit = "1/s^2", .doc = "position gain", .rule = positive()});
    v.field("c_d", c_d, {.unit = "1/s", .doc = "velocity gain", .rule = positive()});
    v.field("c_lambda", c_lambda,
            {.unit = "1/s", .doc = "decay rate of lambda", .rule = positive()});
    v.field("epsilon", epsilon,
            {.unit = "m", .doc = "final virtual-point offset", .rule = positive()});
    v.field("lambda0", lambda0,
            {.unit = "m", .doc = "initial virtual-point offset", .rule = positive()});
    v.field("a_max", a_max, {.unit = "m/s^2", .doc = "limit on |dv/dt|", .rule = positive()});
    v.field("w_dot_max", w_dot_max,
            {.unit = "rad/s^2", .doc = "limit on |dw/dt|", .rule = positive()});
    v.field("v_max", v_max, {.unit = "m/s", .doc = "limit on |v|", .rule = positive()});
    v.field("w_max", w_max, {.unit = "rad/s", .doc = "limit on |w|", .rule = positive()});
    v.field("carrot_acceleration", carrot_acceleration,
            {.unit = "m/s^2",
             .doc = "carrot speed ramp at the start and the end; 0: constant speed, a jump at both",
             .rule = config::atLeast(0.0)});
    v.field("output_rate_hz", output_rate_hz,
            {.unit = "Hz",
             .doc = "rate of the reference samples",
             .rule = config::inRange(1.0, 10000.0)});
    v.field("substeps", substeps,
            {.doc = "RK4 steps per output sample", .rule = config::inRange(1, 1000)});
    v.field("settle_position_tolerance", settle_position_tolerance,
            {.unit = "m",
             .doc = "carrot to virtual point distance that counts as arrived",
             .rule = positive()});
    v.field("settle_speed_tolerance", settle_speed_tolerance,
            {.unit = "m/s, rad/s", .doc = "|v| and |w| that count as stopped", .rule = positive()});
    v.field("settle_time_limit", settle_time_limit,
            {.unit = "s",
             .doc = "longest time after the carrot stops before the reference ends",
             .rule = config::inRange(0.0, 3600.0)});
    v.require(lambda0 > epsilon, "lambda0", "must be greater than epsilon");
    // explicit RK4 on lambda' = -c_lambda (lambda - epsilon) stays monotone for
    // c_lambda * step <= 1; beyond ~2.8 it diverges and the reference becomes NaN
    v.require(c_lambda <= output_rate_hz * static_cast<double>(substeps), "c_lambda",
              "must not exceed output_rate_hz x substeps (one RK4 step must resolve the decay of "
              "lambda)");
  }
};

/// The tracking law (the paper's eq. 5) and the rate at which it runs.
struct TrackingParams {
  double k_x = 1.0;        ///< 1/s, along-track gain: v = k_x x~ + v*
  double k_y = 1.0;        ///< rad/(s m), cross-track gain: w = k_theta theta~ + k_y y~ + w*
  double k_theta = 1.0;    ///< 1/s, heading gain
  bool saturate = false;   ///< clamp the command to |v| <= v_max, |w| <= w_max
  double v_max = 1.5;      ///< m/s, command limit when `saturate`
  double w_max = 0.5;      ///< rad/s, command limit when `saturate`
  double rate_hz = 100.0;  ///< Hz, control rate when run at a fixed rate (e.g. runClosedLoop)

  void visit(config::Visitor& v) {
    using config::atLeast;
    v.field("k_x", k_x, {.unit = "1/s", .doc = "along-track gain", .rule = atLeast(0.0)});
    v.field("k_y", k_y, {.unit = "rad/(s m)", .doc = "cross-track gain", .rule = atLeast(0.0)});
    v.field("k_theta", k_theta, {.unit = "1/s", .doc = "heading gain", .rule = atLeast(0.0)});
    v.field("saturate", saturate, {.doc = "clamp |v| <= v_max and |w| <= w_max"});
    v.field("v_max", v_max,
            {.unit = "m/s", .doc = "command limit when saturate", .rule = config::positive()});
    v.field("w_max", w_max,
            {.unit = "rad/s", .doc = "command limit when saturate", .rule = config::positive()});
    v.field("rate_hz", rate_hz,
            {.unit = "Hz",
             .doc = "control rate when run at a fixed rate",
             .rule = config::inRange(1.0, 10000.0)});
  }
};

/// Everything the control module needs besides the trajectory spec and the speed.
struct ControllerParams {
  std::string name = "near_identity";  ///< label used in reports
  PathParams path;
  NearIdentityParams reference;
  TrackingParams tracking;

  void visit(config::Visitor& v) {
    v.field("name", name, {.doc = "label used in reports"});
    v.field("path", path, {.doc = "spline and arc-length table"});
    v.field("reference", reference, {.doc = "near-identity reference generator"});
    v.field("tracking", tracking, {.doc = "tracking law"});
  }
};

}  // namespace clb::control
