#pragma once
/// \file Allan deviation of a sampled rate signal and the IEEE Std 952 readings of the
/// white-noise density and the bias random walk from it.
///
/// For a rate signal with white noise of density N and a bias random walk of density K,
/// sigma^2(tau) = N^2 / tau + K^2 tau / 3: a line of slope -1/2 in log-log that reads N at
/// tau = 1 s, and one of slope +1/2 that reads K at tau = 3 s.
#include <cstdint>
#include <span>
#include <vector>

namespace clb::sensors {

/// The Allan deviation at one averaging time.
struct AllanPoint {
  double tau_s = 0.0;  ///< averaging time, s (m * tau0)
  double adev = 0.0;   ///< Allan deviation, in the signal's unit
  std::int64_t m = 0;  ///< cluster size, samples
};

/// Overlapping Allan deviation of `rate` (samples every `tau0_s` seconds) at cluster
/// sizes m = 1 ... floor((n - 1) / 2), log-spaced with about `points_per_decade` per
/// decade (distinct integers). O(n) per point, through the cumulative sum. Throws
/// InvalidArgument when fewer than 3 samples or tau0_s <= 0.
std::vector<AllanPoint> allanDeviation(std::span<const double> rate, double tau0_s,
                                       int points_per_decade = 10);

/// Pools the Allan curves of channels with the same noise (e.g. the three axes of an
/// isotropic gyro): the root mean square of their deviations at each point. Precondition:
/// every curve has the same cluster sizes (same length and tau0).
std::vector<AllanPoint> poolAllanCurves(const std::vector<std::vector<AllanPoint>>& curves);

/// A line of fixed slope in log-log: adev(tau) = value_at_1s * tau^slope.
struct AllanLine {
  double slope = 0.0;
  double value_at_1s = 0.0;
  int points_used = 0;
  double at(double tau_s) const;
};

/// Fits a line of the given `slope` to the points with tau in [tau_min_s, tau_max_s], by
/// weighted least squares in log-log: a weighted geometric mean of adev / tau^slope with
/// weights 1 / tau, the inverse of the variance of log adev (which grows with the cluster
/// size as about tau / (2 record)). `points_used` is 0 (and the value NaN) when no point
/// lies in the range.
AllanLine fitAllanLine(const std::vector<AllanPoint>& points, double slope, double tau_min_s,
                       double tau_max_s);

/// White-noise density and bias random walk read from an Allan curve, per IEEE Std 952.
struct AllanNoiseReading {
  double tau_min_s = 0.0;      ///< averaging time of the curve's minimum
  double white_density = 0.0;  ///< N: the -1/2 line at tau = 1 s (unit/sqrt(Hz))
  double random_walk = 0.0;    ///< K: the +1/2 line at tau = 3 s (unit*sqrt(Hz)/s); NaN if unread
  AllanLine white_line;
  AllanLine random_walk_line;
};

/// Reads N and K from `points` of a record `record_s` seconds long. The -1/2 line is fitted
/// over tau <= tau_min / 10 (white noise dominates there); the +1/2 line over
/// [5 tau_min, record_s / 8]: at 5 tau_min the white part adds about 2 % to K, and up to
/// record_s / 8 each point averages at least 8 clusters. When that range is empty the
/// record is too short to read K, and `random_walk` is NaN.
AllanNoiseReading readAllanNoise(const std::vector<AllanPoint>& points, double record_s);

}  // namespace clb::sensors
