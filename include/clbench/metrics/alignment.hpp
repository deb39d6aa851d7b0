#pragma once
/// \file Aligning an estimated trajectory to a reference before scoring it.
///
/// The alignment is fitted to paired positions only (as evo and the RPG trajectory
/// evaluation do): it finds the transform T_ref_est (and for Sim(3) a scale s) that
/// minimizes sum_i |p_ref_i - (s R p_est_i + t)|^2 over the pairs of an Association.
/// - kNone: identity (the reference release's closed-loop scores: no alignment).
/// - kSE3: rotation and translation, Umeyama's closed form with s = 1.
/// - kPosYaw: rotation about world z only plus translation (4-DoF), the unobservable
///   directions of visual-inertial odometry; closed form.
/// - kSim3: rotation, translation and scale (Umeyama), for monocular estimates.
#include <string_view>

#include "clbench/core/trajectory.hpp"
#include "clbench/metrics/tracking_metrics.hpp"

namespace clb::metrics {

enum class Alignment { kNone, kSE3, kPosYaw, kSim3 };

/// "none", "se3", "posyaw" or "sim3"; throws InvalidArgument naming the choices otherwise.
Alignment parseAlignment(std::string_view name);
/// The name parseAlignment() accepts for `kind`.
std::string_view alignmentName(Alignment kind);

/// p_ref = scale * R_ref_est * p_est + t_ref_est.
struct AlignmentResult {
  SE3 T_ref_est = SE3::Identity();
  double scale = 1.0;
};

/// Fits the alignment of `estimate` to `reference` on the positions of `pairs`
/// ((reference index, estimate index), see associate()).
/// Throws InvalidArgument when the pairs do not determine it: kSE3 and kSim3 need at least
/// 3 pairs whose positions are not collinear; kPosYaw needs at least 2 pairs with
/// distinct horizontal positions. kNone always succeeds.
AlignmentResult align(const Trajectory& reference, const Trajectory& estimate,
                      const Association& pairs, Alignment kind);

/// The estimate expressed in the reference's world: T_w_b' = (s R, t) * T_w_b, i.e.
/// positions s R p + t and orientations R R_w_b.
Trajectory applyAlignment(const Trajectory& estimate, const AlignmentResult& alignment);

}  // namespace clb::metrics
