#pragma once
/// \file The near-identity reference generator: a feasible (x, y, theta, v, w) reference
/// that follows a carrot moving along the path (the paper's eqs. 1-4).
#include "clbench/control/controller_params.hpp"
#include "clbench/control/path.hpp"
#include "clbench/control/reference.hpp"

namespace clb::control {

/// Integrates the near-identity generator from `start` (T_w_b, at rest) at time `t0_ns`.
///
/// State: pose g = (x, y, theta) in the path's frame, body velocities V = (v, w) and the
/// offset lambda of the virtual point p = d + lambda R e1 ahead of the robot. Dynamics:
///   g' = g (v, 0, w),  V' = u,  lambda' = -c_lambda (lambda - epsilon),
///   u = c_p R_l^-1 (d* - d - lambda R e1) + c_d (R_l^-1 d*' - V) - c_d lambda' e1
///       - W V - (W - c_lambda I) lambda' e1,
/// with R_l = R diag(1, lambda) and W = [[0, -lambda w], [w / lambda, lambda' / lambda]].
/// The carrot d*(t) moves along the path at `speed` (m/s, > 0) from s = 0 at t0 and stops
/// at the path's end (then d*' = 0); with `carrot_acceleration` > 0 its speed ramps up
/// from 0 and down to 0 at that rate (a trapezoidal profile; triangular on a short path). Limits: u
/// is clamped to |u1| <= a_max and |u2| <= w_dot_max, and set to zero where it would push |v| past
/// v_max or |w| past w_max; after each step v and w are clamped to their limits.
///
/// Fixed-step RK4 at 1 / (output_rate_hz * substeps); output at output_rate_hz. The
/// reference ends at the first output sample after the carrot stopped at which
/// |d* - p| <= settle_position_tolerance and |v|, |w| <= settle_speed_tolerance, or
/// settle_time_limit after the carrot stopped (then `summary().converged` is false).
/// Deterministic: the same inputs give the same samples, bit for bit. Throws
/// InvalidArgument for speed <= 0, lambda0 <= epsilon or substeps < 1 (RateSchedule for a
/// bad output rate).
ReferenceTrajectory generateReference(const HermitePath& path, double speed, const Pose2& start,
                                      const NearIdentityParams& params, TimeNs t0_ns = 0);

}  // namespace clb::control
