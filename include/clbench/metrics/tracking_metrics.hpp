#pragma once
/// \file Scores of one run, as the reference release computes them.
///
/// Tracking error: actual against desired positions paired by time stamp (`associate`,
/// within 0.02 s), no alignment, 3-D distance per pair, run score = RMS. Estimation error: estimate
/// against actual, the same way. Orientation error: angle of q_ref q_est^-1 in degrees.
/// Track loss: 1 - (time span of valid estimates / planned duration).
#include <vector>

#include "clbench/core/trajectory.hpp"

namespace clb::metrics {

/// Pairs of indices (reference, estimate) matched by nearest time stamp, in time order.
struct Association {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::size_t unmatched = 0;  ///< estimate poses in no pair
};

/// evo's association (`evo.core.sync.associate_trajectories`, `matching_time_indices`):
/// each pose of the shorter trajectory (the estimate when both have as many poses) is
/// paired with the pose of the other whose stamp is nearest, when the stamps differ by at
/// most `max_dt_ns`. Of equally near poses the first in the file wins (numpy's argmin),
/// so of two poses with one stamp the first is taken. A pose of the longer trajectory may
/// be paired more than once; each pose of the shorter one is paired at most once. Stamps
/// must not decrease (repeats allowed); a negative `max_dt_ns` pairs nothing.
Association associate(const Trajectory& reference, const Trajectory& estimate, TimeNs max_dt_ns);

/// Statistics of a series of errors.
struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
  double min = 0.0;
  double std = 0.0;  ///< population standard deviation (divides by count)
};
ErrorStats errorStats(std::vector<double> errors);

/// Per-pair 3-D position errors (m) and orientation errors (deg) of an association.
std::vector<double> positionErrors(const Trajectory& reference, const Trajectory& estimate,
                                   const Association& association);
std::vector<double> orientationErrorsDeg(const Trajectory& reference, const Trajectory& estimate,
                                         const Association& association);

/// 1 - (valid span / planned duration), clamped to [0, 1]; `valid_span_ns` is the time
/// covered by valid estimates.
double trackLoss(TimeNs valid_span_ns, TimeNs planned_duration_ns);

/// The default pairing tolerance of the reference release: 0.02 s. The scores of
/// `clbench run` use it.
inline constexpr TimeNs kDefaultMaxPairingDtNs = 20 * kNsPerMs;
/// evo's default `max_diff`: 0.01 s. The default `--max-dt` of `clbench eval`.
inline constexpr TimeNs kEvoMaxPairingDtNs = 10 * kNsPerMs;

}  // namespace clb::metrics
