#pragma once
/// \file Simulated time: integer nanoseconds and drift-free rate schedules.
///
/// Every timestamp in clbench is an int64 count of nanoseconds on the simulation clock.
/// Seconds appear only locally, as a `dt` for integration.
#include <cstdint>
#include <limits>

namespace clb {

/// A point or span of simulated time, in nanoseconds.
using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerSecond = 1'000'000'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kTimeNever = std::numeric_limits<TimeNs>::max();

/// Nanoseconds to seconds.
constexpr double toSeconds(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }
/// Seconds to nanoseconds, rounded to the nearest nanosecond (halves away from zero).
TimeNs fromSeconds(double t_s);
/// Milliseconds to nanoseconds, rounded to the nearest nanosecond.
TimeNs fromMilliseconds(double t_ms);

/// CPU time consumed by the calling thread (CLOCK_THREAD_CPUTIME_ID), in ns: the measured
/// latency model's clock, and the per-stage timing logs of estimators. Not simulated time.
TimeNs threadCpuTimeNs();

/// Sample times `t_k = t0 + k * period` of a fixed-rate sensor, computed exactly with
/// integer arithmetic so that they never drift, even when the period is not a whole
/// number of nanoseconds (30 Hz: t_k = t0 + floor(k * 1e9 / 30)).
class RateSchedule {
 public:
  /// `rate_hz` > 0 with at most three decimals (e.g. 30, 200, 29.97); throws
  /// `InvalidArgument` otherwise. `t0_ns` is the time of sample 0.
  RateSchedule(double rate_hz, TimeNs t0_ns = 0);

  /// Time of sample k (k >= 0).
  TimeNs at(std::int64_t k) const;
  /// Index of the last sample at or before `t_ns`; -1 when `t_ns < t0`.
  std::int64_t indexAtOrBefore(TimeNs t_ns) const;
  /// Index of the first sample at or after `t_ns` (0 when `t_ns <= t0`).
  std::int64_t indexAtOrAfter(TimeNs t_ns) const;
  /// Time of the first sample strictly after `t_ns`.
  TimeNs nextAfter(TimeNs t_ns) const;

  double rateHz() const { return static_cast<double>(num_) / static_cast<double>(den_); }
  /// Mean period in seconds (1 / rate).
  double periodSeconds() const { return static_cast<double>(den_) / static_cast<double>(num_); }
  TimeNs t0() const { return t0_; }

 private:
  TimeNs t0_;
  std::int64_t num_;  // rate = num_ / den_ Hz, reduced
  std::int64_t den_;
};

}  // namespace clb
