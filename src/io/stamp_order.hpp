#pragma once
// Internal to clb::io: the stamp order every trajectory reader checks, and the UTF-8
// byte-order mark some editors put in front of a text file.
#include <cstddef>
#include <string>
#include <string_view>

#include "clbench/core/log.hpp"
#include "clbench/core/trajectory.hpp"
#include "clbench/io/tum.hpp"
#include "io/parse_errors.hpp"

namespace clb::io::internal {

/// `text` without a leading UTF-8 byte-order mark (evo skips it too).
inline std::string_view withoutUtf8Bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

/// Appends poses whose stamps must not decrease. A stamp equal to the previous one (two
/// poses with one stamp, as real SLAM outputs and ground truth contain) is kept and
/// counted; `warnRepeats()` logs them once per file. A decreasing stamp throws FileError
/// naming the line.
class NonDecreasingStamps {
 public:
  explicit NonDecreasingStamps(const std::string& origin) : origin_(origin) {}

  void append(Trajectory& out, const StampedPose& p, int line) {
    if (!out.empty()) {
      const TimeNs prev = out.back().t_ns;
      if (p.t_ns < prev) {
        fail(origin_, line,
             "time stamps go backwards: " + formatSecondsExact(p.t_ns) + " s after " +
                 formatSecondsExact(prev) + " s (line " + std::to_string(prev_line_) + ")");
      }
      if (p.t_ns == prev && repeats_++ == 0) {
        first_line_ = line;
        first_t_ns_ = p.t_ns;
      }
    }
    prev_line_ = line;
    out.push_back(p);
  }

  /// Poses whose stamp equals the previous pose's.
  std::size_t repeats() const { return repeats_; }

  /// One warning for the whole file when stamps repeat.
  void warnRepeats() const {
    if (repeats_ == 0) return;
    log::warning(origin_, ": ", repeats_, repeats_ == 1 ? " pose repeats" : " poses repeat",
                 " the time stamp of the pose before (first at line ", first_line_,
                 ", t = ", formatSecondsExact(first_t_ns_), " s); kept, as evo keeps them");
  }

 private:
  std::string origin_;
  int prev_line_ = 0;
  std::size_t repeats_ = 0;
  int first_line_ = 0;
  TimeNs first_t_ns_ = 0;
};

}  // namespace clb::io::internal
