#pragma once
/// \file Scores of one run, as the reference release computes them.
///
/// Tracking error: actual against desired positions paired by time stamp (within 0.02 s),
/// no alignment, 3-D distance per pair, run score = RMS. Estimation error: estimate
/// against actual, the same way. Orientation error: angle of q_ref q_est^-1 in degrees.
/// Track loss: 1 - (time span of valid estimates / planned duration).
#include <vector>

#include "clbench/core/trajectory.hpp"

namespace clb::metrics {

/// Pairs of indices (reference, estimate) matched by nearest time stamp.
struct Association {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::size_t unmatched = 0;  ///< estimate samples with no reference within the limit
};

/// For every sample of `estimate`, the nearest sample of `reference` within `max_dt_ns`.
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

/// The default pairing tolerance of the reference release: 0.02 s.
inline constexpr TimeNs kDefaultMaxPairingDtNs = 20 * kNsPerMs;

}  // namespace clb::metrics
