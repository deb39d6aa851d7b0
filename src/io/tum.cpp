#include "clbench/io/tum.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "clbench/core/error.hpp"
#include "clbench/core/files.hpp"

#include "io/stamp_order.hpp"

namespace clb::io {

std::string formatSecondsExact(TimeNs t_ns) {
  const bool negative = t_ns < 0;
  const std::uint64_t a =
      negative ? static_cast<std::uint64_t>(-(t_ns + 1)) + 1 : static_cast<std::uint64_t>(t_ns);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(a / 1'000'000'000ULL),
                static_cast<unsigned long long>(a % 1'000'000'000ULL));
  return buf;
}

bool parseSecondsExact(const std::string& text, TimeNs& t_ns) {
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  std::int64_t whole = 0, frac = 0;
  int digits = 0;
  bool any = false, round_up = false;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, any = true) {
    whole = whole * 10 + (text[i] - '0');
    if (whole > 9'000'000'000LL) return false;
  }
  if (i < text.size() && text[i] == '.') {
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]));
         ++i, any = true) {
      if (digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++digits;
      } else if (digits == 9) {
        round_up = text[i] >= '5';
        ++digits;
      }
    }
  }
  if (!any || i != text.size()) {
    // not plain decimal: accept exponent forms through double, rounded to the ns
    double x = 0.0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc() || end != text.data() + text.size() || !(std::abs(x) < 9.0e9))
      return false;
    t_ns = fromSeconds(x);
    return true;
  }
  for (int d = std::min(digits, 9); d < 9; ++d) frac *= 10;
  const std::int64_t magnitude = whole * kNsPerSecond + frac + (round_up ? 1 : 0);
  t_ns = negative ? -magnitude : magnitude;
  return true;
}

std::string toTum(const Trajectory& trajectory) {
  std::string out;
  char buf[256];
  for (const StampedPose& p : trajectory) {
    const Vec3 t = p.T_w_b.translation();
    const Quat q(p.T_w_b.linear());
    std::snprintf(buf, sizeof buf, " %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", t.x(), t.y(), t.z(),
                  q.x(), q.y(), q.z(), q.w());
    out += formatSecondsExact(p.t_ns);
    out += buf;
  }
  return out;
}

Trajectory parseTum(const std::string& text, const std::string& origin) {
  Trajectory out;
  internal::NonDecreasingStamps order(origin);
  std::istringstream in{std::string(internal::withoutUtf8Bom(text))};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    // fields are separated by any run of spaces or tabs (evo needs single spaces)
    std::istringstream fields(line);
    std::string stamp;
    double v[7];
    fields >> stamp;
    for (double& x : v) fields >> x;
    std::string rest;
    StampedPose p;
    if (!fields || (fields >> rest) || !parseSecondsExact(stamp, p.t_ns)) {
      internal::fail(origin, number, "expected 8 numbers 't x y z qx qy qz qw'");
    }
    for (const double x : v) {
      if (!std::isfinite(x)) internal::fail(origin, number, "non-finite value");
    }
    const Quat q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      internal::fail(origin, number, "quaternion is not unit length");
    }
    p.T_w_b = makeSE3(q.normalized(), Vec3(v[0], v[1], v[2]));
    order.append(out, p, number);
  }
  order.warnRepeats();
  return out;
}

Trajectory readTum(const std::filesystem::path& path) {
  return parseTum(readFile(path), path.string());
}

void writeTum(const std::filesystem::path& path, const Trajectory& trajectory) {
  writeFileAtomic(path, toTum(trajectory));
}

}  // namespace clb::io
