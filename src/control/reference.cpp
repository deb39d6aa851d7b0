#include "clbench/control/reference.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "clbench/core/error.hpp"

namespace clb::control {

ReferenceTrajectory::ReferenceTrajectory(std::vector<ReferenceState> samples, double rate_hz,
                                         const ReferenceSummary& summary)
    : samples_(std::move(samples)),
      schedule_(rate_hz, samples_.empty() ? 0 : samples_.front().t_ns),
      summary_(summary) {
  CLB_CHECK(!samples_.empty(), "a reference needs at least one sample");
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    CLB_CHECK(samples_[k].t_ns == schedule_.at(static_cast<std::int64_t>(k)), "reference sample ",
              k, " is not on the ", rate_hz, " Hz schedule");
  }
}

ReferenceState ReferenceTrajectory::desired(TimeNs t_ns) const {
  if (t_ns <= startTime() || t_ns >= endTime()) {
    ReferenceState rest = t_ns <= startTime() ? samples_.front() : samples_.back();
    if (t_ns != rest.t_ns) {
      rest.v = 0.0;
      rest.w = 0.0;
    }
    rest.t_ns = t_ns;
    return rest;
  }
  const auto k = static_cast<std::size_t>(schedule_.indexAtOrBefore(t_ns));
  const ReferenceState& a = samples_[k];
  const ReferenceState& b = samples_[k + 1];
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  ReferenceState s;
  s.t_ns = t_ns;
  s.T_w_b.x = a.T_w_b.x + alpha * (b.T_w_b.x - a.T_w_b.x);
  s.T_w_b.y = a.T_w_b.y + alpha * (b.T_w_b.y - a.T_w_b.y);
  s.T_w_b.theta = wrapAngle(a.T_w_b.theta + alpha * wrapAngle(b.T_w_b.theta - a.T_w_b.theta));
  s.v = a.v + alpha * (b.v - a.v);
  s.w = a.w + alpha * (b.w - a.w);
  return s;
}

double ReferenceTrajectory::pathLength() const {
  double length = 0.0;
  for (std::size_t k = 1; k < samples_.size(); ++k) {
    length += std::hypot(samples_[k].T_w_b.x - samples_[k - 1].T_w_b.x,
                         samples_[k].T_w_b.y - samples_[k - 1].T_w_b.y);
  }
  return length;
}

std::string formatTum(const ReferenceTrajectory& reference) {
  std::string out;
  out.reserve(reference.samples().size() * 96);
  char line[256];
  for (const ReferenceState& s : reference.samples()) {
    const Quat q = quaternionFromYaw(s.T_w_b.theta);
    const std::lldiv_t sec = std::lldiv(std::llabs(s.t_ns), kNsPerSecond);
    std::snprintf(line, sizeof line, "%s%lld.%09lld %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n",
                  s.t_ns < 0 ? "-" : "", sec.quot, sec.rem, s.T_w_b.x, s.T_w_b.y, 0.0, q.x() + 0.0,
                  q.y() + 0.0, q.z() + 0.0, q.w() + 0.0);  // + 0.0: no "-0"
    out += line;
  }
  return out;
}

}  // namespace clb::control
