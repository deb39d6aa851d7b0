#include "clbench/core/time.hpp"

#include <time.h>

#include <cmath>
#include <numeric>

#include "clbench/core/error.hpp"

namespace clb {
namespace {
__extension__ typedef __int128 Int128;  // exact k * 1e9 * den products
}  // namespace

TimeNs fromSeconds(double t_s) {
  if (!std::isfinite(t_s) || std::abs(t_s) > 9.2e9) {
    throw InvalidArgument(internal::concat("time ", t_s, " s is not representable in ns"));
  }
  return static_cast<TimeNs>(std::llround(t_s * 1e9));
}

TimeNs fromMilliseconds(double t_ms) { return fromSeconds(t_ms * 1e-3); }

RateSchedule::RateSchedule(double rate_hz, TimeNs t0_ns) : t0_(t0_ns) {
  // the rate as an exact fraction num/den with den = 1000 (three decimals), reduced
  const double milli = rate_hz * 1000.0;
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || rate_hz > 1e9 ||
      std::abs(milli - std::round(milli)) > 1e-6 * std::max(1.0, milli)) {
    throw InvalidArgument(
        internal::concat("rate ", rate_hz, " Hz must be > 0, <= 1e9 and have at most 3 decimals"));
  }
  num_ = std::llround(milli);
  den_ = 1000;
  const std::int64_t g = std::gcd(num_, den_);
  num_ /= g;
  den_ /= g;
}

TimeNs RateSchedule::at(std::int64_t k) const {
  CLB_CHECK(k >= 0, "sample index ", k);
  // t_k = t0 + floor(k * den * 1e9 / num), in 128-bit to avoid overflow
  const Int128 offset = static_cast<Int128>(k) * den_ * kNsPerSecond / num_;
  return t0_ + static_cast<TimeNs>(offset);
}

std::int64_t RateSchedule::indexAtOrBefore(TimeNs t_ns) const {
  if (t_ns < t0_) return -1;
  // largest k with floor(k * den * 1e9 / num) <= dt  <=>  k * den * 1e9 < (dt + 1) * num
  const Int128 dt = t_ns - t0_;
  const Int128 step = static_cast<Int128>(den_) * kNsPerSecond;
  const Int128 k = ((dt + 1) * num_ - 1) / step;
  return static_cast<std::int64_t>(k);
}

std::int64_t RateSchedule::indexAtOrAfter(TimeNs t_ns) const {
  if (t_ns <= t0_) return 0;
  std::int64_t k = indexAtOrBefore(t_ns);
  return at(k) == t_ns ? k : k + 1;
}

TimeNs RateSchedule::nextAfter(TimeNs t_ns) const {
  if (t_ns < t0_) return t0_;
  return at(indexAtOrBefore(t_ns) + 1);
}

TimeNs threadCpuTimeNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

}  // namespace clb
