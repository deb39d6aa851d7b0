#pragma once
/// \file Relative pose error over travelled-distance segments (KITTI odometry benchmark,
/// RPG trajectory evaluation).
///
/// For a segment length d and every start pair i of an Association (in the estimate's time
/// order), the end pair j is the first one at which the reference has travelled at least d
/// since i (distance along the paired reference poses). The error of the relative motion is
/// E = (T_ref_i^-1 T_ref_j)^-1 (T_est_i^-1 T_est_j): translation error |t(E)| in metres and
/// in percent of d, rotation error angle(E) in degrees, yaw error |yaw(E)| in degrees.
/// Relative errors do not depend on a rigid alignment of the estimate (they do on its scale).
#include <cstddef>
#include <vector>

#include "clbench/core/trajectory.hpp"
#include "clbench/metrics/tracking_metrics.hpp"

namespace clb::metrics {

/// Errors of all segments of one length. count == 0 when the path is shorter than the
/// segment; the error fields are then 0.
struct RelativeErrorStats {
  double segment_m = 0.0;           ///< m, segment length on the reference
  std::size_t count = 0;            ///< segments evaluated
  double trans_rmse_m = 0.0;        ///< m, RMS of |t(E)|
  double trans_mean_percent = 0.0;  ///< %, mean of 100 |t(E)| / segment_m
  double rot_mean_deg = 0.0;        ///< deg, mean rotation angle of E
  double yaw_mean_deg = 0.0;        ///< deg, mean |yaw of E|
};

/// One entry per segment length, in the order given. Preconditions: every segment > 0;
/// the pairs index into `ref` and `est` (throws InvalidArgument otherwise).
std::vector<RelativeErrorStats> relativeErrors(const Trajectory& ref, const Trajectory& est,
                                               const Association& pairs,
                                               const std::vector<double>& segments_m);

/// m, length of the polyline through the trajectory's positions.
double travelledDistance(const Trajectory& trajectory);

}  // namespace clb::metrics
